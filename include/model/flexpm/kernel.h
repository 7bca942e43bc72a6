/* flexpm/kernel.h — the fpm_model struct and the per-chain kernel that both
 * simulation formulations share: the model layer's interface to the
 * layers above it (metrics, sim, and the study's design evaluation).
 *
 * The mass matrix of Eq. (16) is block diagonal: one (2+r)×(2+r) block per
 * chain in u_i = (ρ_i, β_i, η_i1 … η_ir) and a diagonal platform block.
 * The hot paths work chain by chain; the dense n × n functions of
 * flexpm/model.h assemble these blocks for tests and linearization.
 */
#ifndef FLEXPM_KERNEL_H
#define FLEXPM_KERNEL_H

#include "flexpm/model.h"

#define FPM_NC_MAX (2 + FPM_MAX_MODES)  /* chain coordinates */
#define FPM_NX_MAX FPM_SERVO_STATES_MAX /* controller states per chain */
#define FPM_PADE_MAX 3

/* The controller states of one chain (docs/servo.md §1–4): offsets in the
 * chain's block of nx states, −1 where the term is off.  Computed once from
 * the params (servo.c); all zero (nx = 0, ideal = 1) for the ideal PD. */
typedef struct {
  int nx;
  int xf, integ, pade, F, V; /* filter, integral, first Padé state, current loop, amplifier */
  int npade;
  /* [N/N] Padé of e^(−σ), σ = sT: den σ^N + Σ a_k σ^k, output Σ c_k z_k + d u */
  double pade_a[FPM_PADE_MAX], pade_c[FPM_PADE_MAX], pade_d;
  int friction; /* c_v, F_c or F_d non-zero */
  int sampled;  /* f_s > 0: the loop is computed at the samples (§4) */
  int ideal;    /* nothing of docs/servo.md is on */
} fpm_servo_layout;

struct fpm_model {
  fpm_params p;
  int r; /* modes per link */
  int n; /* 9 + 3r */
  fpm_mode_integrals mi;
  /* link */
  double l, rhoA, m, EI;
  double K[FPM_MAX_MODES][FPM_MAX_MODES]; /* (EI/l³) K̂ */
  /* platform */
  double mp, Ip, R;
  double ms;
  /* rails: unit vector a_i and start point A_i = −D a_i */
  double a[3][2], A[3][2];
  /* platform vertices: cos, sin of the vertex angles φ_i */
  double vertex[3][2];
  /* PZT: c, ψ_j(ξ2) − ψ_j(ξ1) and ψ'_j(a2) − ψ'_j(a1) (per metre) */
  double c_pzt;
  double dpsi[FPM_MAX_MODES], ddpsi[FPM_MAX_MODES];
  /* the servo as built */
  fpm_servo_layout sv;
};

/* State of one chain: coordinates, rates and the platform pose. */
typedef struct {
  double u[FPM_NC_MAX];  /* ρ, β, η_1 … η_r */
  double ud[FPM_NC_MAX]; /* rates */
} fpm_chain_state;

/* sin and cos of β_i and of θ_i = φ_i + φ: the trigonometry of one chain's
 * pose, made once by the kinematics (or from the angles) and shared by
 * every term; the angles α_i − β_i and θ_i follow from the sums. */
typedef struct {
  double sb, cb;   /* sin, cos β */
  double sth, cth; /* sin, cos θ */
} fpm_chain_trig;

/* Whether a complete state needs the link angles β_i themselves.  The
 * right-hand sides, the quadratures and the inputs use only their cosine
 * and sine (fpm_chain_trig, from the geometry without atan2) and the rates
 * β̇_i; the two atan2 a chain that β_i costs were 7 % of a simulation.
 * Without them q[FPM_Q_BETA(i)] is NaN, so that a use shows in every
 * result; the outputs and everything that is not a right-hand side take
 * them. */
typedef enum { FPM_WITH_ANGLES, FPM_WITHOUT_ANGLES } fpm_angles;

/* fpm_model_complete_state that also keeps each chain's trigonometry
 * (tr may be NULL), with or without the angles β_i. */
fpm_status fpm_model_complete_state_trig(const fpm_model *m, const double *z, const double *zdot,
                                         double *q, double *qdot, fpm_chain_trig tr[3],
                                         fpm_angles angles, fpm_error *err);

/* Trigonometry and modal sums of one chain state, computed once and shared
 * by the mass, velocity, constraint and tangent terms. */
typedef struct {
  double sn, cs;               /* sin, cos (α_i − β) */
  double sb, cb;               /* sin, cos β */
  double sth, cth;             /* sin, cos θ, θ = φ_i + φ */
  double w, wd;                /* tip deflection Σ_j η_j and its rate */
  double W1, W2, E1d, W2d;     /* eᵀη, ηᵀM̂η, eᵀη̇, ηᵀM̂η̇ */
  double Meta[FPM_MAX_MODES];  /* M̂ η */
  double Metad[FPM_MAX_MODES]; /* M̂ η̇ */
} fpm_chain_geom;

/* Terms of one chain's equations, evaluated at one state. */
typedef struct {
  int nc; /* 2 + r */
  fpm_chain_geom g;
  double h[FPM_NC_MAX];              /* velocity terms Ṁu̇ − ∂T/∂u */
  double w, wd;                      /* tip deflection Σ_j η_j and its rate */
  double M[FPM_NC_MAX * FPM_NC_MAX]; /* mass block, row-major */
  double f[FPM_NC_MAX];              /* Q − h − ∂V/∂u */
  double Gu[2 * FPM_NC_MAX];         /* ∂Γ/∂u (2 × nc) */
  double GX[2 * 3];                  /* ∂Γ/∂X_p (2 × 3) */
  double bias[2];                    /* Ġ q̇ */
  double gam[2];                     /* Γ */
} fpm_chain_terms;

/* Derivatives of the model's derived constants along one design-parameter
 * direction (src/model/design.c fills it; the tangents read it). */
typedef struct {
  double m, ms, mp, Ip;        /* link, slider, platform masses, inertia */
  double EI_rel;               /* δEI/EI, so δK = EI_rel · K */
  double c_pzt;                /* moment per volt */
  double dpsi[FPM_MAX_MODES];  /* δ(ψ_j(ξ2) − ψ_j(ξ1)) */
  double ddpsi[FPM_MAX_MODES]; /* δ(ψ'_j(a2) − ψ'_j(a1)) */
  double kp, kd, kf;
  double ki, tau_f, tau_v; /* servo gains and lags (zero where the term is off) */
  double Eh2;              /* δ(E h/2), the stress per unit curvature */
} fpm_model_dot;

/* How design parameter ID moves the derived constants of m (design.c). */
void fpm_design_model_dot(const fpm_model *m, fpm_design_id id, fpm_model_dot *d);

/* Mode integrals of the first r modes by quadrature (modes.c). */
void fpm_mode_integrals_compute(fpm_gamma_kind kind, int r, fpm_mode_integrals *mi);

/* First-order changes of fpm_chain_terms (tangent.c). */
typedef struct {
  fpm_chain_geom dg; /* δ of the trigonometry and modal sums */
  double dM[FPM_NC_MAX * FPM_NC_MAX];
  double df[FPM_NC_MAX];
  double dGu[2 * FPM_NC_MAX];
  double dGX[2 * 3];
  double dbias[2];
  double dgam[2];
} fpm_chain_dterms;

/* Tangent of fpm_chain_eval at (s, X, Xd) with voltage V, along the state
 * direction (ds, dX, dXd), input changes dF, dV and constants md. */
void fpm_chain_tangent(const fpm_model *m, int i, const fpm_chain_state *s,
                       const fpm_chain_terms *ct, const fpm_chain_state *ds, const double dX[3],
                       const double Xd[3], const double dXd[3], double V, double dF, double dV,
                       const fpm_model_dot *md, fpm_chain_dterms *dt);

/* Tangent of Eq. (7) for chain i at the pose of geometry g: δρ, δβ from δX
 * and δw. */
void fpm_chain_ik_tangent(const fpm_model *m, int i, const fpm_chain_geom *g, const double dX[3],
                          double dw, double *drho, double *dbeta);

/* Tangent of the dependent rates (ρ̇, β̇) of the velocity constraint; g is
 * the primal geometry, bd the primal β̇. */
void fpm_chain_rates_tangent(const fpm_model *m, int i, const fpm_chain_geom *g, double bd,
                             const double Xd[3], const double dX[3], const double dXd[3],
                             double dbeta, double dw, double dwd, double out[2]);

/* PD forces and voltages from precomputed slider references (model.c). */
void fpm_inputs_eval(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                     const double *q, const double *qd, fpm_inputs *u);

/* Tangent of fpm_inputs_eval: δF, δV (zero where V is saturated). */
void fpm_inputs_tangent(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                        const fpm_inputs *u, const double *q, const double *qd, const double *dq,
                        const double *dqd, const fpm_model_dot *md, double dF[3], double dV[3]);

/* Tangent of the commanded (unclamped) voltages u.V_cmd. */
void fpm_voltage_command_tangent(const fpm_model *m, const double *qd, const double *dqd,
                                 const fpm_model_dot *md, double dVc[3]);

/* ---- the servo as built (servo.c, docs/servo.md) ---- */

/* Fill m->sv from m->p. */
void fpm_servo_layout_init(fpm_model *m);

/* Which side of its clamps each chain is on: the PZT voltage (±v_max,
 * docs/model.md §3) and the drive's force after the delay (±F_max,
 * docs/servo.md §1), −1 or +1 at the limit of that sign, 0 free.  The
 * integrator holds a pattern fixed between the switches it locates
 * (src/sim/driver.c), so that each piece of the run is smooth. */
typedef struct {
  int V[3], F[3];
} fpm_clamps;

/* Inputs with the controller: x the 3 · nx controller states (NULL when
 * nx = 0), hold the sampled commands (NULL: continuous); writes u and, when
 * xdot != NULL, the rates of x.  The clamps are as lock has them, whatever
 * the commands' values (a command past its limit while free, or back
 * inside while clamped, is the pattern's smooth continuation up to the
 * switch); lock == NULL decides from the values.  A held (sampled) force
 * command is clamped by its value.  With the ideal layout, no hold and no
 * lock this is fpm_inputs_eval, bit for bit. */
void fpm_servo_eval_clamped(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                            const double *q, const double *qd, const double *x, const double *hold,
                            const fpm_clamps *lock, fpm_inputs *u, double *xdot);

/* The pattern the values of u give (u from fpm_servo_eval_clamped). */
void fpm_clamps_of(const fpm_model *m, const fpm_inputs *u, fpm_clamps *c);

/* First-order changes of the inputs (continuous controller). */
typedef struct {
  double F[3];      /* applied force */
  double V[3];      /* applied voltage */
  double F_cmd[3];  /* force command before the clamp */
  double V_cmd[3];  /* voltage command before the clamp */
  double F_rail[3]; /* rail friction */
} fpm_inputs_dot;

/* Tangent of fpm_servo_eval_clamped at (q, q̇, x) with primal u along (δq, δq̇, δx)
 * and constants md: δ of the inputs and, when dxdot != NULL, of ẋ. */
void fpm_servo_tangent(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                       const fpm_inputs *u, const double *q, const double *qd, const double *x,
                       const double *dq, const double *dqd, const double *dx,
                       const fpm_model_dot *md, fpm_inputs_dot *du, double *dxdot);

/* The force on slider i's coordinate: actuator and rail forces. */
static inline double fpm_inputs_rail_total(const fpm_model *m, const fpm_inputs *u, int i)
{
  return m->sv.friction ? u->F[i] + u->F_rail[i] : u->F[i];
}

/* The controller of one chain linearized at rest (docs/servo.md §5; the
 * tanh friction left out, the clamps inactive):
 *   ẋ = A x + B (e, ė, s),   (F, V) = C x + D (e, ė, s),
 * e = −δρ_i, s = Σ_j Δψ_j δη̇_ij (the patch's slope-rate difference, V_cmd =
 * −k_f s).  Row-major; A is nx × nx, B nx × 3, C 2 × nx, D 2 × 3. */
typedef struct {
  int nx;
  double A[FPM_NX_MAX * FPM_NX_MAX], B[FPM_NX_MAX * 3];
  double C[2 * FPM_NX_MAX], D[2 * 3];
} fpm_servo_linear;

void fpm_servo_linearize(const fpm_model *m, fpm_servo_linear *L);
/* Its derivative along the design direction md. */
void fpm_servo_linearize_dot(const fpm_model *m, const fpm_model_dot *md, fpm_servo_linear *dL);

/* Trigonometry and modal sums of chain i at state s and platform angle X[2]. */
void fpm_chain_geometry(const fpm_model *m, int i, const fpm_chain_state *s, const double X[3],
                        fpm_chain_geom *g);

/* Mass block (Eq. 16, paper or full), velocity terms h, constraint blocks
 * and bias for chain i at state s and platform pose X, Xd. */
void fpm_chain_mass(const fpm_model *m, int i, const fpm_chain_state *s, double *M);
void fpm_chain_velocity_terms(const fpm_model *m, int i, const fpm_chain_state *s, double *h);
void fpm_chain_constraint(const fpm_model *m, int i, const fpm_chain_state *s, const double X[3],
                          const double Xd[3], fpm_chain_terms *ct);

/* All terms of chain i; F and V are the chain's actuator force and voltage. */
void fpm_chain_eval(const fpm_model *m, int i, const fpm_chain_state *s, const double X[3],
                    const double Xd[3], double F, double V, fpm_chain_terms *ct);
/* The same from the pose's trigonometry tr. */
void fpm_chain_eval_trig(const fpm_model *m, int i, const fpm_chain_state *s,
                         const fpm_chain_trig *tr, const double X[3], const double Xd[3], double F,
                         double V, fpm_chain_terms *ct);

/* Solve [a_i, k × (l b + w n)] (ρ̇, β̇)ᵀ = v for chain i at angle beta and
 * tip deflection w; returns the determinant (= √(l² + w² − S²) on the
 * model's branch). */
double fpm_chain_solve_dependent(const fpm_model *m, int i, double beta, double w,
                                 const double v[2], double out[2]);
/* The same with the trigonometry of g. */
double fpm_chain_solve_dependent_g(const fpm_model *m, int i, const fpm_chain_geom *g,
                                   const double v[2], double out[2]);
/* Solve Dᵀ x = v (the multipliers from the ρ and β equations). */
double fpm_chain_solve_dependent_transposed(const fpm_model *m, int i, const fpm_chain_geom *g,
                                            const double v[2], double out[2]);

/* Column in q of chain i's coordinate c (0 ρ, 1 β, 2 + j η_j). */
static inline int fpm_chain_col(const fpm_model *m, int i, int c)
{
  return c == 0 ? FPM_Q_RHO(i) : c == 1 ? FPM_Q_BETA(i) : FPM_Q_ETA(m->r, i, c - 2);
}

/* Gather chain i's state from full q, q̇. */
void fpm_chain_gather(const fpm_model *m, int i, const double *q, const double *qd,
                      fpm_chain_state *s);

/* Input voltage of chain i's patch before saturation, Eq. (32). */
double fpm_chain_pzt_voltage_raw(const fpm_model *m, const fpm_chain_state *s);

#endif
