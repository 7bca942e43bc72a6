/* flexpm/model.h — the flexible 3-PRR manipulator: assumed modes,
 * kinematics, energies, constraints and inputs (Kang & Mills 2002).
 *
 * An fpm_model holds everything derived once from an fpm_params (mode
 * integrals by quadrature, rail geometry, PZT coefficients).  Its functions
 * evaluate the terms of Lagrange's equations of the first kind, Eq. (18),
 *
 *     M(q) q̈ + h(q, q̇) + ∂V/∂q = Q(t, q, q̇) + G(q)ᵀ λ,   Γ(q) = 0,
 *
 * in the generalized coordinates of Eq. (15),
 *
 *     q = [ρ1 ρ2 ρ3 | β1 β2 β3 | x_p y_p φ | η11 … η1r | η21 … | η31 … η3r],
 *
 * n = 9 + 3r.  Both simulation formulations (flexpm/sim.h) are built from
 * these terms.  Dense outputs are row-major.
 */
#ifndef FLEXPM_MODEL_H
#define FLEXPM_MODEL_H

#include <stddef.h>

#include "flexpm/params.h"
#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fpm_model fpm_model;

/* Index of ρ_i, β_i, platform coordinate k (0 x, 1 y, 2 φ) and η_ij in q
 * (i = 0…2 chain, j = 0…r−1 mode; all 0-based). */
#define FPM_Q_RHO(i) (i)
#define FPM_Q_BETA(i) (3 + (i))
#define FPM_Q_PLAT(k) (6 + (k))
#define FPM_Q_ETA(r, i, j) (9 + (i) * (r) + (j))

/* Validate the model-level parameters, compute mode integrals and check
 * that the home pose has a real root of Eq. (7) inside the rail stroke. */
fpm_status fpm_model_create(const fpm_params *p, fpm_model **out, fpm_error *err);
void fpm_model_free(fpm_model *m);

const fpm_params *fpm_model_params(const fpm_model *m);
int fpm_model_modes(const fpm_model *m);   /* r */
int fpm_model_ncoords(const fpm_model *m); /* n = 9 + 3r */
double fpm_model_circumradius(const fpm_model *m);

/* ---- assumed modes, Eq. (14) ------------------------------------------ */

/* γ_j for mode j = 1, 2, …: the paper's (j + ¼)π or the root of
 * tan γ = tanh γ next to it. */
double fpm_gamma(fpm_gamma_kind kind, int j);

/* ψ(ξ) and its first three derivatives with respect to ξ, for γ. */
void fpm_shape(double gamma, double xi, double d[4]);

typedef struct {
  int r;
  double gamma[FPM_MAX_MODES];
  double e[FPM_MAX_MODES];                   /* ∫₀¹ ψ_j dξ */
  double f[FPM_MAX_MODES];                   /* ∫₀¹ ξ ψ_j dξ */
  double Mhat[FPM_MAX_MODES][FPM_MAX_MODES]; /* ∫₀¹ ψ_j ψ_k dξ */
  double Khat[FPM_MAX_MODES][FPM_MAX_MODES]; /* ∫₀¹ ψ_j'' ψ_k'' dξ */
} fpm_mode_integrals;

const fpm_mode_integrals *fpm_model_mode_integrals(const fpm_model *m);

/* Link constants: mass per length ρ_A, mass m = ρ_A l, bending stiffness EI. */
double fpm_model_link_mass(const fpm_model *m);
double fpm_model_link_EI(const fpm_model *m);

/* ---- kinematics, Eqs. (3)–(7) and (23)–(24) ---------------------------- */

/* Eq. (7), branch ρ = M − √(l² + w² − S²): slider positions and link angles
 * for platform pose X = (x_p, y_p, φ) and tip deflections w_i.  Fails with
 * FPM_ERR_NO_IK_ROOT (and the chain) when the root is not real, and with
 * FPM_ERR_SINGULAR when it is (nearly) double. */
fpm_status fpm_model_inverse_kinematics(const fpm_model *m, const double X[3], const double w[3],
                                        double rho[3], double beta[3], fpm_error *err);

/* Complete q and q̇ from the independent coordinates (X_p, η) and their rates
 * through Eq. (7) and the velocity constraint (the embedded formulation).
 * zdot NULL means at rest; qdot may be NULL when only q is wanted. */
fpm_status fpm_model_complete_state(const fpm_model *m, const double *z, const double *zdot,
                                    double *q, double *qdot, fpm_error *err);

/* Γ(q) (6), G = ∂Γ/∂q (6 × n) and the bias Ġ q̇ (6) of the acceleration
 * constraint G q̈ + Ġ q̇ = 0. */
void fpm_model_constraints(const fpm_model *m, const double *q, double g[6]);
void fpm_model_constraint_jacobian(const fpm_model *m, const double *q, double *G);
void fpm_model_constraint_bias(const fpm_model *m, const double *q, const double *qdot,
                               double b[6]);

/* ---- energies and equations of motion, Eqs. (16)–(22) ------------------ */

void fpm_model_mass_matrix(const fpm_model *m, const double *q, double *M);
/* h = Ṁ q̇ − ∂T/∂q (Coriolis and centrifugal terms). */
void fpm_model_velocity_terms(const fpm_model *m, const double *q, const double *qdot, double *h);
/* ∂V/∂q with V = ½ Σ_i ∫ EI (w_i'')² dx. */
void fpm_model_elastic_forces(const fpm_model *m, const double *q, double *k);
double fpm_model_kinetic_energy(const fpm_model *m, const double *q, const double *qdot);
double fpm_model_strain_energy(const fpm_model *m, const double *q);

/* ---- move, servo and PZT, Eqs. (31)–(35) ------------------------------- */

/* Desired platform pose and velocity at t, Eq. (35). */
void fpm_model_desired_pose(const fpm_model *m, double t, double X[3], double Xdot[3]);

/* Whether Eq. (35) gives the same pose and velocity, bit for bit, at t1
 * and t2: at home before the move (t <= 0), at rest at its end after it
 * (t >= duration), or t1 == t2.  Then what follows from the pose alone
 * (the slider references) need not be computed again. */
int fpm_model_same_desired_pose(const fpm_model *m, double t1, double t2);

/* Desired slider positions and rates from the rigid inverse kinematics. */
fpm_status fpm_model_desired_sliders(const fpm_model *m, double t, double rho[3], double rhodot[3],
                                     fpm_error *err);

typedef struct {
  double F[3];      /* actuator forces [N] */
  double V[3];      /* PZT voltages [V] (after saturation) */
  double V_cmd[3];  /* voltages the feedback commands, before the ±v_max clamp [V] */
  int saturated[3]; /* 1 where |V| was clamped to v_max */
  /* The servo as built (docs/servo.md); in the ideal PD, F_cmd = F_bar = F
   * and F_rail = 0. */
  double F_cmd[3];        /* force command after the loop delay, before the clamp [N] */
  double F_bar[3];        /* the command the current loop tracks (clamped, or held) [N] */
  int force_saturated[3]; /* 1 where |F_cmd| was clamped to force_max */
  double F_rail[3];       /* rail friction and disturbance on slider i [N] */
} fpm_inputs;

/* PD forces (Eq. 31, corrected sign) and L-type PZT voltages (Eq. 32). */
fpm_status fpm_model_inputs(const fpm_model *m, double t, const double *q, const double *qdot,
                            fpm_inputs *u, fpm_error *err);

/* ---- the servo as built (docs/servo.md) --------------------------------- */

#define FPM_SERVO_STATES_MAX 7 /* controller states per chain, at most */

/* Controller states per chain (derivative filter, integral, Padé delay,
 * current loop, amplifier); 0 for the ideal PD.  A simulation state holds
 * the mechanical coordinates, then 3 blocks of this many states. */
int fpm_model_servo_states(const fpm_model *m);
/* 1 if the model has rail friction or disturbance forces. */
int fpm_model_has_rail_forces(const fpm_model *m);
/* 1 if any term of docs/servo.md is away from the ideal PD of docs/model.md §3. */
int fpm_model_servo_extended(const fpm_model *m);
int fpm_params_servo_extended(const fpm_params *p);

/* Initial controller states (x_f(0) = e(0), all others 0). */
fpm_status fpm_model_servo_initial(const fpm_model *m, const double *q, double *x, fpm_error *err);
/* Power of the rail forces Σ F_rail,i ρ̇_i [W]. */
double fpm_model_rail_power(const fpm_model *m, const fpm_inputs *u, const double *qdot);
/* Generalized forces Q of the inputs: F_i on ρ_i (25) and c V_i Δψ'_j on η_ij (33). */
void fpm_model_generalized_forces(const fpm_model *m, const fpm_inputs *u, double *Q);
/* Power of the inputs, Qᵀ q̇ [W]. */
double fpm_model_input_power(const fpm_model *m, const fpm_inputs *u, const double *qdot);

/* Eq. (34) for mode j (1-based) and patch ends a1 < a2 [m]:
 * (ψ_j(a2) − ψ_j(a1)) (ψ'_j(a2) − ψ'_j(a1)), with ψ' = dψ/dx. */
double fpm_model_sign_condition(const fpm_model *m, int j, double a1, double a2);

#ifdef __cplusplus
}
#endif
#endif
