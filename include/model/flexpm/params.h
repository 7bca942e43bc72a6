/* flexpm/params.h — the plain-number description of one manipulator design
 * and one simulation (SI units, angles in radians).
 *
 * The config layer (flexpm/config.h) fills this struct from YAML; the model
 * and simulation stages take it as their only input, so they can be driven
 * from C without any file (see tests/).  Defaults are those of
 * docs/model.md (the paper's manipulator, Tables I–III).
 */
#ifndef FLEXPM_PARAMS_H
#define FLEXPM_PARAMS_H

#ifdef __cplusplus
extern "C" {
#endif

#define FPM_MAX_MODES 8 /* r = 0 … 8 assumed modes per link */
#define FPM_NCHAINS 3
#define FPM_PI 3.14159265358979323846
#define FPM_MAX_SAMPLES 1000000 /* output rows of one simulation */

typedef enum { FPM_KE_PAPER = 0, FPM_KE_FULL = 1 } fpm_kinetic_energy;
typedef enum { FPM_GAMMA_PAPER = 0, FPM_GAMMA_EXACT = 1 } fpm_gamma_kind;
typedef enum { FPM_FORM_EMBEDDED = 0, FPM_FORM_MULTIPLIERS = 1 } fpm_formulation;

typedef struct {
  /* manipulator (Table I, docs/model.md §1) */
  double rail_angle[FPM_NCHAINS];   /* α_i [rad] */
  double rail_offset;               /* D [m]: rail start A_i = −D·a_i */
  double rail_stroke;               /* usable ρ range [0, stroke] [m] */
  double link_length;               /* l [m] */
  double platform_side;             /* s [m] */
  double vertex_angle[FPM_NCHAINS]; /* φ_i of vertex i in platform frame [rad] */
  double slider_mass;               /* m_s [kg] */
  double platform_mass;             /* m_p [kg] */
  double platform_inertia;          /* I_p [kg m²], used when !platform_inertia_auto */
  int platform_inertia_auto;        /* 1: I_p = m_p s²/12 (thin equilateral plate) */

  /* link (Table II) */
  char material[64];     /* configs/materials.yaml name, or "custom" */
  double density;        /* [kg/m³] */
  double youngs_modulus; /* E [Pa] */
  double yield_strength; /* [Pa]: stress constraints only, not the model */
  double width;          /* b [m] */
  double thickness;      /* h [m] */

  /* model */
  int modes;                         /* r, 0 … FPM_MAX_MODES; 0 = rigid links */
  fpm_kinetic_energy kinetic_energy; /* Eq. (16) as printed, or with −w·β̇·b_i */
  fpm_gamma_kind gamma;              /* γ_j = (j+¼)π, or roots of tan γ = tanh γ */
  fpm_formulation formulation;       /* independent coordinates, or Eq. (18) */
  double baumgarte;                  /* multipliers: stabilization rate [1/s] */

  /* PD servo, Eq. (31) with corrected sign (Table III) */
  double kp; /* [N/m] */
  double kd; /* [N s/m] */

  /* the servo as built (docs/servo.md §1, §4); every default gives back
   * the ideal PD above (docs/model.md §3) */
  double ki;           /* integral gain k_i [N/(m s)] */
  double tau_f;        /* derivative filter τ_f [s], 0 = ideal derivative */
  double force_max;    /* drive force limit F_max [N], unless force_unlimited */
  int force_unlimited; /* 1: no force limit (the default) */
  double loop_delay;   /* T [s], Padé approximant of order pade_order */
  int pade_order;      /* N, 1 … 3 */
  double tau_a;        /* current-loop lag τ_a [s] */
  double sample_rate;  /* f_s [Hz] of the sampled controller, 0 = continuous */

  /* rail friction and disturbance on each slider (docs/servo.md §2) */
  double friction_coulomb;                /* F_c [N] */
  double friction_viscous;                /* c_v [N s/m] */
  double friction_velocity;               /* v_s [m/s], smoothing of the Coulomb term */
  double slider_disturbance[FPM_NCHAINS]; /* F_d,i [N] along the rail */

  /* PZT patch and L-type feedback, Eqs. (32)–(33) */
  int pzt_enabled;
  double kf;                 /* [V s/m] */
  double a1, a2;             /* patch ends from B_i [m] */
  double v_max;              /* saturation [V] */
  int saturate;              /* 1: clamp V to ±v_max */
  double pzt_youngs_modulus; /* E_p [Pa] */
  double d31;                /* [m/V] */
  double pzt_width;          /* b_p [m] */
  double pzt_thickness;      /* t_p [m] */
  double pzt_density;        /* [kg/m³], moving mass only */
  double tau_v;              /* amplifier lag τ_v [s] (docs/servo.md §3) */

  /* desired move, Eq. (35) */
  double home_x, home_y; /* [m] */
  double home_phi;       /* [rad] */
  double stroke;         /* x_f [m] */
  double duration;       /* t_f [s] */
  double direction;      /* direction of the move in the X–Y plane [rad] */

  /* simulation */
  double horizon; /* [s] */
  double rtol, atol;
  double output_dt; /* [s] */
  long max_steps;   /* CVODES mxstep per output interval */

  /* metrics */
  double settle_band;    /* [m] */
  double ks_rho;         /* KS sharpness, relative to the references */
  double force_ref;      /* [N] */
  double stress_ref;     /* [Pa] */
  double deflection_ref; /* [m] */

  /* initial link deflection η_ij(0) (zero for the paper's move) [m] */
  double eta0[FPM_NCHAINS][FPM_MAX_MODES];
} fpm_params;

/* Fill p with the defaults of docs/model.md (the paper's manipulator, r = 3,
 * PZT on). */
void fpm_params_default(fpm_params *p);

/* Effective platform inertia I_p [kg m²]. */
double fpm_params_platform_inertia(const fpm_params *p);

/* PZT bending moment per volt, perfectly bonded static model (docs/model.md §3):
 * c = E_p d31 b_p (h + t_p)/2 [N m/V]. */
double fpm_params_moment_per_volt(const fpm_params *p);

/* ---- design parameters ------------------------------------------------
 *
 * A design parameter is named once, by its config key ("pzt.a1"), in one
 * table (src/model/design.c) that also says how it enters the model's
 * derived constants (link mass, EI, PZT moment per volt, ψ at the patch
 * ends …).  Optimizers, --set, gradcheck and reports all use these names. */

typedef enum {
  FPM_DP_A1,             /* pzt.a1 [m] */
  FPM_DP_A2,             /* pzt.a2 [m] */
  FPM_DP_KP,             /* control.kp [N/m] */
  FPM_DP_KD,             /* control.kd [N s/m] */
  FPM_DP_KF,             /* pzt.kf [V s/m] */
  FPM_DP_WIDTH,          /* link.width [m] */
  FPM_DP_THICKNESS,      /* link.thickness [m] */
  FPM_DP_YOUNGS_MODULUS, /* link.youngs_modulus [Pa] */
  FPM_DP_DENSITY,        /* link.density [kg/m³] */
  FPM_DP_PLATFORM_MASS,  /* manipulator.platform_mass [kg] */
  FPM_DP_SLIDER_MASS,    /* manipulator.slider_mass [kg] */
  FPM_DP_KI,             /* control.ki [N/(m s)] */
  FPM_DP_TAU_F,          /* control.derivative_filter_tau [s] */
  FPM_DP_TAU_V,          /* pzt.amplifier_tau [s] */
  FPM_NDESIGN
} fpm_design_id;

typedef struct {
  const char *name; /* the config key */
  const char *unit;
  const char *what;
} fpm_design_info;

const fpm_design_info *fpm_design_info_of(fpm_design_id id);
/* Id of a design parameter by its config key, or −1. */
int fpm_design_find(const char *name);
double fpm_design_get(const fpm_params *p, fpm_design_id id);
/* 0 if the term of parameter ID is off at p, so that the model has no
 * state to differentiate (control.ki, control.derivative_filter_tau and
 * pzt.amplifier_tau at 0: their states exist only for positive values);
 * 1 otherwise. */
int fpm_design_active(const fpm_params *p, fpm_design_id id);
void fpm_design_set(fpm_params *p, fpm_design_id id, double v);

#ifdef __cplusplus
}
#endif
#endif
