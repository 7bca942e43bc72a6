/* servo.c — the servo as it is built (docs/servo.md §1–5): the position
 * loop of each chain with a filtered derivative, an integral term, the loop
 * delay as a Padé approximant, the force limit after the delay and the
 * current-loop lag; rail friction and a constant drag on each slider; the
 * PZT amplifier lag.  With every parameter at its default the layout is
 * "ideal" and the inputs are those of Eqs. (31)–(32) (docs/model.md §3),
 * computed by fpm_inputs_eval itself.
 *
 * Chain i (e = ρ_di − ρ_i, ė = ρ̇_di − ρ̇_i; docs/servo.md §1):
 *   u = k_p e + k_d D + k_i I,  D = ė, or D = (e − x_f)/τ_f, ẋ_f = D,  İ = e
 *   ũ = P_N(s; T) u   (controllable form in σ = sT, zero initial state)
 *   ū = clamp(ũ, ±F_max),  τ_a Ḟ = ū − F  (or F = ū)
 *   Q_ρ += −c_v ρ̇ − F_c tanh(ρ̇/v_s) + F_d,i   (§2)
 *   τ_v V̇ = clamp(V_cmd) − V  (or V = clamp(V_cmd))   (§3)
 * With the sampled controller (§4) ū is the held command hold[i] (clamped
 * here) and only the current loop and the amplifier are states.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/kernel.h"

/* ---- layout ------------------------------------------------------------- */

/* [N/N] Padé of e^(−σ): den Σ q_k σ^k, q_k = (2N−k)! N! / ((2N)! k! (N−k)!),
 * num Σ q_k (−σ)^k.  Monic den σ^N + Σ a_k σ^k; output weights c_k =
 * a_k ((−1)^k − (−1)^N) of z_{k+1} = σ^k z_1, feedthrough d = (−1)^N. */
static void pade_coefficients(int N, fpm_servo_layout *L)
{
  double fact[7] = {1, 1, 2, 6, 24, 120, 720}, q[FPM_PADE_MAX + 1];
  for (int k = 0; k <= N; k++)
    q[k] = fact[2 * N - k] * fact[N] / (fact[2 * N] * fact[k] * fact[N - k]);
  L->pade_d = N % 2 ? -1.0 : 1.0;
  for (int k = 0; k < N; k++) {
    L->pade_a[k] = q[k] / q[N];
    L->pade_c[k] = L->pade_a[k] * ((k % 2 ? -1.0 : 1.0) - L->pade_d);
  }
}

void fpm_servo_layout_init(fpm_model *m)
{
  const fpm_params *p = &m->p;
  fpm_servo_layout *L = &m->sv;
  memset(L, 0, sizeof *L);
  L->xf = L->integ = L->pade = L->F = L->V = -1;
  L->sampled = p->sample_rate > 0.0;
  if (!L->sampled) {
    if (p->tau_f > 0.0) L->xf = L->nx++;
    if (p->ki > 0.0) L->integ = L->nx++;
    if (p->loop_delay > 0.0) {
      L->pade = L->nx;
      L->npade = p->pade_order;
      L->nx += L->npade;
      pade_coefficients(L->npade, L);
    }
  }
  if (p->tau_a > 0.0) L->F = L->nx++;
  if (p->pzt_enabled && p->tau_v > 0.0) L->V = L->nx++;
  L->friction = p->friction_viscous != 0.0 || p->friction_coulomb != 0.0 ||
    p->slider_disturbance[0] != 0.0 || p->slider_disturbance[1] != 0.0 ||
    p->slider_disturbance[2] != 0.0;
  L->ideal = L->nx == 0 && !L->friction && !L->sampled && p->force_unlimited;
}

int fpm_model_servo_states(const fpm_model *m)
{
  return m->sv.nx;
}
int fpm_model_has_rail_forces(const fpm_model *m)
{
  return m->sv.friction;
}
int fpm_model_servo_extended(const fpm_model *m)
{
  return !m->sv.ideal;
}

int fpm_params_servo_extended(const fpm_params *p)
{
  fpm_model *m = calloc(1, sizeof *m);
  if (!m) return 1;
  m->p = *p;
  fpm_servo_layout_init(m);
  int ext = !m->sv.ideal;
  free(m);
  return ext;
}

/* ---- evaluation ---------------------------------------------------------- */

/* The PID command u of chain i and the rates of x_f and I (§1). */
static double pid_command(const fpm_model *m, double e, double ed, const double *x, double *xd)
{
  const fpm_servo_layout *L = &m->sv;
  const fpm_params *p = &m->p;
  double D = ed;
  if (L->xf >= 0) {
    D = (e - x[L->xf]) / p->tau_f;
    xd[L->xf] = D;
  }
  double u = p->kp * e + p->kd * D;
  if (L->integ >= 0) {
    u += p->ki * x[L->integ];
    xd[L->integ] = e;
  }
  return u;
}

/* ũ = P_N(s; T) u and the rates of the Padé states z (z_{k+1} = σ^k z_1). */
static double pade_output(const fpm_model *m, double u, const double *z, double *zd)
{
  const fpm_servo_layout *L = &m->sv;
  const double T = m->p.loop_delay;
  double out = L->pade_d * u, top = u;
  for (int k = 0; k < L->npade; k++) {
    out += L->pade_c[k] * z[k];
    top -= L->pade_a[k] * z[k];
  }
  for (int k = 0; k + 1 < L->npade; k++)
    zd[k] = z[k + 1] / T;
  zd[L->npade - 1] = top / T;
  return out;
}

/* Force command, clamp and current loop of chain i (§1, §4); lock: the
 * side of the clamp (−1, 0, +1), or NULL for the command's value. */
static void chain_force(const fpm_model *m, int i, double e, double ed, const double *x,
                        const double *hold, const int *lock, fpm_inputs *u, double *xd)
{
  const fpm_servo_layout *L = &m->sv;
  const fpm_params *p = &m->p;
  double c;
  if (hold) {
    c = hold[i];
    lock = NULL; /* constant between samples: clamped by its value */
  } else {
    c = pid_command(m, e, ed, x, xd);
    if (L->pade >= 0) c = pade_output(m, c, x + L->pade, xd + L->pade);
  }
  u->F_cmd[i] = c;
  if (p->force_unlimited)
    u->force_saturated[i] = 0;
  else
    u->force_saturated[i] = lock ? *lock != 0 : fabs(c) > p->force_max;
  if (u->force_saturated[i])
    u->F_bar[i] = lock ? *lock * p->force_max : copysign(p->force_max, c);
  else
    u->F_bar[i] = c;
  if (L->F >= 0) {
    u->F[i] = x[L->F];
    xd[L->F] = (u->F_bar[i] - u->F[i]) / p->tau_a;
  } else {
    u->F[i] = u->F_bar[i];
  }
}

/* Rail friction and drag on slider i (§2). */
static double rail_force(const fpm_params *p, int i, double rhod)
{
  return -p->friction_viscous * rhod - p->friction_coulomb * tanh(rhod / p->friction_velocity) +
    p->slider_disturbance[i];
}

/* The voltage clamp of chain i as the lock has it. */
static void lock_voltage(const fpm_model *m, int i, int side, fpm_inputs *u)
{
  if (!m->p.pzt_enabled || !m->p.saturate) return;
  u->saturated[i] = side != 0;
  u->V[i] = side ? side * m->p.v_max : u->V_cmd[i];
}

void fpm_servo_eval_clamped(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                            const double *q, const double *qd, const double *x, const double *hold,
                            const fpm_clamps *lock, fpm_inputs *u, double *xdot)
{
  const fpm_servo_layout *L = &m->sv;
  /* V_cmd, its clamp and the ideal force first; the terms of the servo as
   * built then replace what they change. */
  fpm_inputs_eval(m, rho_d, rhod_d, q, qd, u);
  for (int i = 0; lock && i < 3; i++)
    lock_voltage(m, i, lock->V[i], u);
  if (L->ideal && !hold) return;
  for (int i = 0; i < 3; i++) {
    double xd[FPM_NX_MAX] = {0};
    const double *xi = x ? x + i * L->nx : NULL;
    double e = rho_d[i] - q[FPM_Q_RHO(i)], ed = rhod_d[i] - qd[FPM_Q_RHO(i)];
    chain_force(m, i, e, ed, xi, hold, lock ? &lock->F[i] : NULL, u, xd);
    if (L->V >= 0) {
      double Vc = u->V[i]; /* the clamped command */
      u->V[i] = xi[L->V];
      xd[L->V] = (Vc - u->V[i]) / m->p.tau_v;
    }
    u->F_rail[i] = L->friction ? rail_force(&m->p, i, qd[FPM_Q_RHO(i)]) : 0.0;
    if (xdot) memcpy(xdot + i * L->nx, xd, sizeof(double) * (size_t)L->nx);
  }
}

void fpm_clamps_of(const fpm_model *m, const fpm_inputs *u, fpm_clamps *c)
{
  for (int i = 0; i < 3; i++) {
    c->V[i] = u->saturated[i] ? (u->V_cmd[i] > 0.0 ? 1 : -1) : 0;
    c->F[i] = u->force_saturated[i] && !m->sv.sampled ? (u->F_cmd[i] > 0.0 ? 1 : -1) : 0;
  }
}

/* ---- tangent ------------------------------------------------------------- */

static double pid_tangent(const fpm_model *m, double e, double ed, const double *x, double de,
                          double ded, const double *dx, const fpm_model_dot *md, double *dxd)
{
  const fpm_servo_layout *L = &m->sv;
  const fpm_params *p = &m->p;
  double D = ed, dD = ded;
  if (L->xf >= 0) {
    D = (e - x[L->xf]) / p->tau_f;
    dD = (de - dx[L->xf] - D * md->tau_f) / p->tau_f;
    dxd[L->xf] = dD;
  }
  double du = md->kp * e + p->kp * de + md->kd * D + p->kd * dD;
  if (L->integ >= 0) {
    du += md->ki * x[L->integ] + p->ki * dx[L->integ];
    dxd[L->integ] = de;
  }
  return du;
}

static double pade_tangent(const fpm_model *m, double du, const double *dz, double *dzd)
{
  /* pade_output is linear in (u, z) with constant coefficients. */
  return pade_output(m, du, dz, dzd);
}

static void voltage_tangent(const fpm_model *m, int i, const fpm_inputs *u, const double *qd,
                            const double *dqd, const double *xi, const double *dxi,
                            const fpm_model_dot *md, fpm_inputs_dot *du, double *dxd)
{
  const fpm_servo_layout *L = &m->sv;
  const int r = m->r;
  double v = 0.0, dv = 0.0;
  for (int j = 0; m->p.pzt_enabled && j < r; j++) {
    v += m->dpsi[j] * qd[FPM_Q_ETA(r, i, j)];
    dv += md->dpsi[j] * qd[FPM_Q_ETA(r, i, j)] + m->dpsi[j] * dqd[FPM_Q_ETA(r, i, j)];
  }
  du->V_cmd[i] = m->p.pzt_enabled ? -md->kf * v - m->p.kf * dv : 0.0;
  double dVc = u->saturated[i] ? 0.0 : du->V_cmd[i];
  if (L->V < 0) {
    du->V[i] = dVc;
    return;
  }
  /* τ_v V̇ = Vc − V */
  double Vc = u->saturated[i] ? copysign(m->p.v_max, u->V_cmd[i]) : u->V_cmd[i];
  double rate = (Vc - xi[L->V]) / m->p.tau_v;
  du->V[i] = dxi[L->V];
  dxd[L->V] = (dVc - dxi[L->V] - rate * md->tau_v) / m->p.tau_v;
}

void fpm_servo_tangent(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                       const fpm_inputs *u, const double *q, const double *qd, const double *x,
                       const double *dq, const double *dqd, const double *dx,
                       const fpm_model_dot *md, fpm_inputs_dot *du, double *dxdot)
{
  const fpm_servo_layout *L = &m->sv;
  const fpm_params *p = &m->p;
  if (L->ideal) {
    /* Eqs. (31)–(32): the tangents of the ideal PD, bit for bit. */
    fpm_inputs_tangent(m, rho_d, rhod_d, u, q, qd, dq, dqd, md, du->F, du->V);
    fpm_voltage_command_tangent(m, qd, dqd, md, du->V_cmd);
    memcpy(du->F_cmd, du->F, sizeof du->F);
    memset(du->F_rail, 0, sizeof du->F_rail);
    return;
  }
  for (int i = 0; i < 3; i++) {
    double dxd[FPM_NX_MAX] = {0};
    const double *xi = x ? x + i * L->nx : NULL, *dxi = dx ? dx + i * L->nx : NULL;
    double e = rho_d[i] - q[FPM_Q_RHO(i)], ed = rhod_d[i] - qd[FPM_Q_RHO(i)];
    double c = pid_tangent(m, e, ed, xi, -dq[FPM_Q_RHO(i)], -dqd[FPM_Q_RHO(i)], dxi, md, dxd);
    if (L->pade >= 0) c = pade_tangent(m, c, dxi + L->pade, dxd + L->pade);
    du->F_cmd[i] = c;
    double dbar = u->force_saturated[i] ? 0.0 : c; /* a clamped force does not move */
    if (L->F >= 0) {
      du->F[i] = dxi[L->F];
      dxd[L->F] = (dbar - dxi[L->F]) / p->tau_a;
    } else {
      du->F[i] = dbar;
    }
    voltage_tangent(m, i, u, qd, dqd, xi, dxi, md, du, dxd);
    du->F_rail[i] = 0.0;
    if (L->friction) {
      double rd = qd[FPM_Q_RHO(i)], th = tanh(rd / p->friction_velocity);
      du->F_rail[i] =
        -(p->friction_viscous + p->friction_coulomb * (1.0 - th * th) / p->friction_velocity) *
        dqd[FPM_Q_RHO(i)];
    }
    if (dxdot) memcpy(dxdot + i * L->nx, dxd, sizeof(double) * (size_t)L->nx);
  }
}

/* ---- public entries ----------------------------------------------------- */

fpm_status fpm_model_servo_initial(const fpm_model *m, const double *q, double *x, fpm_error *err)
{
  const fpm_servo_layout *L = &m->sv;
  double rd[3], rdd[3];
  memset(x, 0, sizeof(double) * (size_t)(3 * L->nx));
  if (L->xf < 0) return FPM_OK;
  fpm_status st = fpm_model_desired_sliders(m, 0.0, rd, rdd, err);
  for (int i = 0; st == FPM_OK && i < 3; i++)
    x[i * L->nx + L->xf] = rd[i] - q[FPM_Q_RHO(i)]; /* x_f(0) = e(0) */
  return st;
}

double fpm_model_rail_power(const fpm_model *m, const fpm_inputs *u, const double *qdot)
{
  double P = 0.0;
  for (int i = 0; m->sv.friction && i < 3; i++)
    P += u->F_rail[i] * qdot[FPM_Q_RHO(i)];
  return P;
}

/* ---- linearization at rest (§5) ----------------------------------------- */

/* Gains and lags (value and derivative), in the order of g[] below. */
enum { G_KP, G_KD, G_KI, G_TF, G_TV, G_KF, NG };

/* One entry and its derivative. */
typedef struct {
  double v, d;
} dual;

static dual dmul(dual a, dual b)
{
  return (dual){a.v * b.v, a.d * b.v + a.v * b.d};
}
static dual ddiv(dual a, dual b)
{
  return (dual){a.v / b.v, (a.d - a.v / b.v * b.d) / b.v};
}
static dual dadd(dual a, dual b)
{
  return (dual){a.v + b.v, a.d + b.d};
}
static dual dconst(double v)
{
  return (dual){v, 0.0};
}

typedef struct {
  int nx;
  dual A[FPM_NX_MAX][FPM_NX_MAX], B[FPM_NX_MAX][3], C[2][FPM_NX_MAX], D[2][3];
} dual_lin;

/* u = Cu x + Du w of the PID part (w = e, ė, s). */
static void pid_linear(const fpm_model *m, const dual *g, dual_lin *S, dual *Cu, dual *Du)
{
  const fpm_servo_layout *L = &m->sv;
  Du[0] = g[G_KP];
  Du[1] = g[G_KD];
  if (L->xf >= 0) {
    dual kt = ddiv(g[G_KD], g[G_TF]), it = ddiv(dconst(1.0), g[G_TF]);
    Du[0] = dadd(g[G_KP], kt);
    Du[1] = dconst(0.0);
    Cu[L->xf] = (dual){-kt.v, -kt.d};
    S->A[L->xf][L->xf] = (dual){-it.v, -it.d};
    S->B[L->xf][0] = it;
  }
  if (L->integ >= 0) {
    Cu[L->integ] = g[G_KI];
    S->B[L->integ][0] = dconst(1.0);
  }
}

/* ũ = d u + Σ c_k z_k and the Padé rows of A, B (T is not a design
 * parameter, so only the gains inside Cu, Du carry derivatives). */
static void pade_linear(const fpm_model *m, dual_lin *S, dual *Cu, dual *Du)
{
  const fpm_servo_layout *L = &m->sv;
  const double T = m->p.loop_delay;
  const int z0 = L->pade, N = L->npade;
  for (int k = 0; k + 1 < N; k++)
    S->A[z0 + k][z0 + k + 1] = dconst(1.0 / T);
  for (int c = 0; c < L->nx; c++)
    S->A[z0 + N - 1][c] = dmul(Cu[c], dconst(1.0 / T));
  for (int k = 0; k < N; k++)
    S->A[z0 + N - 1][z0 + k].v -= L->pade_a[k] / T;
  for (int w = 0; w < 3; w++)
    S->B[z0 + N - 1][w] = dmul(Du[w], dconst(1.0 / T));
  for (int c = 0; c < L->nx; c++)
    Cu[c] = dmul(Cu[c], dconst(L->pade_d));
  for (int k = 0; k < N; k++)
    Cu[z0 + k].v += L->pade_c[k];
  for (int w = 0; w < 3; w++)
    Du[w] = dmul(Du[w], dconst(L->pade_d));
}

static void build_linear(const fpm_model *m, const dual *g, dual_lin *S)
{
  const fpm_servo_layout *L = &m->sv;
  const fpm_params *p = &m->p;
  dual Cu[FPM_NX_MAX], Du[3] = {{0, 0}, {0, 0}, {0, 0}};
  memset(S, 0, sizeof *S);
  memset(Cu, 0, sizeof Cu);
  S->nx = L->nx;
  pid_linear(m, g, S, Cu, Du);
  if (L->pade >= 0) pade_linear(m, S, Cu, Du);
  if (L->F >= 0) {
    for (int c = 0; c < L->nx; c++)
      S->A[L->F][c] = dmul(Cu[c], dconst(1.0 / p->tau_a));
    S->A[L->F][L->F].v -= 1.0 / p->tau_a;
    for (int w = 0; w < 3; w++)
      S->B[L->F][w] = dmul(Du[w], dconst(1.0 / p->tau_a));
    S->C[0][L->F] = dconst(1.0);
  } else {
    memcpy(S->C[0], Cu, sizeof(dual) * (size_t)L->nx);
    memcpy(S->D[0], Du, sizeof Du);
  }
  dual nkf = {-g[G_KF].v, -g[G_KF].d}; /* V_cmd = −k_f s */
  if (L->V >= 0) {
    dual it = ddiv(dconst(1.0), g[G_TV]);
    S->A[L->V][L->V] = (dual){-it.v, -it.d};
    S->B[L->V][2] = ddiv(nkf, g[G_TV]);
    S->C[1][L->V] = dconst(1.0);
  } else {
    S->D[1][2] = nkf;
  }
}

static void gains(const fpm_model *m, const fpm_model_dot *md, dual *g)
{
  const fpm_params *p = &m->p;
  g[G_KP] = (dual){p->kp, md ? md->kp : 0.0};
  g[G_KD] = (dual){p->kd, md ? md->kd : 0.0};
  g[G_KI] = (dual){p->ki, md ? md->ki : 0.0};
  g[G_TF] = (dual){p->tau_f, md ? md->tau_f : 0.0};
  g[G_TV] = (dual){p->tau_v, md ? md->tau_v : 0.0};
  g[G_KF] = (dual){p->kf, md ? md->kf : 0.0};
}

static void take(const dual_lin *S, int deriv, fpm_servo_linear *L)
{
  const int nx = S->nx;
  L->nx = nx;
  for (int a = 0; a < nx; a++) {
    for (int b = 0; b < nx; b++)
      L->A[a * nx + b] = deriv ? S->A[a][b].d : S->A[a][b].v;
    for (int w = 0; w < 3; w++)
      L->B[a * 3 + w] = deriv ? S->B[a][w].d : S->B[a][w].v;
  }
  for (int o = 0; o < 2; o++) {
    for (int b = 0; b < nx; b++)
      L->C[o * nx + b] = deriv ? S->C[o][b].d : S->C[o][b].v;
    for (int w = 0; w < 3; w++)
      L->D[o * 3 + w] = deriv ? S->D[o][w].d : S->D[o][w].v;
  }
}

void fpm_servo_linearize(const fpm_model *m, fpm_servo_linear *L)
{
  dual g[NG];
  dual_lin S;
  gains(m, NULL, g);
  build_linear(m, g, &S);
  take(&S, 0, L);
}

void fpm_servo_linearize_dot(const fpm_model *m, const fpm_model_dot *md, fpm_servo_linear *dL)
{
  dual g[NG];
  dual_lin S;
  gains(m, md, g);
  build_linear(m, g, &S);
  take(&S, 1, dL);
}
