/* model.c — fpm_model construction and the assembled (dense) model terms.
 *
 * The dense functions gather the per-chain blocks of chain.c into the n × n
 * and 6 × n matrices of Eq. (18); they serve the linearization and the
 * tests, while the integrators work block by block.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/kernel.h"

/* The servo as built (docs/servo.md §6): the same rules as the config keys,
 * for models made from C. */
static fpm_status check_servo(const fpm_params *p, fpm_error *err)
{
  const double nonneg[] = {p->ki,
                           p->tau_f,
                           p->loop_delay,
                           p->tau_a,
                           p->sample_rate,
                           p->friction_coulomb,
                           p->friction_viscous,
                           p->tau_v};
  for (size_t k = 0; k < sizeof nonneg / sizeof nonneg[0]; k++)
    if (!(nonneg[k] >= 0.0) || !isfinite(nonneg[k]))
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "a servo gain, time constant, rate or friction coefficient is "
                           "negative (docs/servo.md §6)");
  if (p->pade_order < 1 || p->pade_order > 3)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "control.delay_pade_order = %d is outside 1 … 3",
                         p->pade_order);
  if (!p->force_unlimited && !(p->force_max > 0.0))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "control.force_max must be positive");
  if (!(p->friction_velocity > 0.0))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "manipulator.rail_friction_velocity must be positive");
  if (p->sample_rate > 0.0 && p->sample_rate * p->duration < 10.0)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "control.sample_rate = %g Hz gives fewer than 10 samples in the "
                         "%g s move",
                         p->sample_rate, p->duration);
  return FPM_OK;
}

static fpm_status check_params(const fpm_params *p, fpm_error *err)
{
  if (p->modes < 0 || p->modes > FPM_MAX_MODES)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "model.modes = %d is outside 0 … %d", p->modes,
                         FPM_MAX_MODES);
  const double pos[] = {p->link_length, p->platform_side,  p->slider_mass, p->platform_mass,
                        p->density,     p->youngs_modulus, p->width,       p->thickness,
                        p->rail_stroke, p->duration,       p->horizon};
  for (size_t k = 0; k < sizeof pos / sizeof pos[0]; k++)
    if (!(pos[k] > 0.0) || !isfinite(pos[k]))
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "a length, mass, stiffness or time parameter is not positive");
  if (!p->platform_inertia_auto && !(p->platform_inertia > 0.0))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "platform inertia must be positive");
  if (p->pzt_enabled && !(p->a1 >= 0.0 && p->a1 < p->a2 && p->a2 <= p->link_length))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "PZT patch [%g, %g] m must satisfy 0 <= a1 < a2 <= l = %g m", p->a1, p->a2,
                         p->link_length);
  return check_servo(p, err);
}

static void derive_pzt(fpm_model *m)
{
  /* Δψ and Δψ' between the patch ends; ψ' per metre is (1/l) dψ/dξ. */
  const fpm_params *p = &m->p;
  double x1 = p->a1 / m->l, x2 = p->a2 / m->l;
  m->c_pzt = p->pzt_enabled ? fpm_params_moment_per_volt(p) : 0.0;
  for (int j = 0; j < m->r; j++) {
    double d1[4], d2[4];
    fpm_shape(m->mi.gamma[j], x1, d1);
    fpm_shape(m->mi.gamma[j], x2, d2);
    m->dpsi[j] = d2[0] - d1[0];
    m->ddpsi[j] = (d2[1] - d1[1]) / m->l;
  }
}

/* A desired path that cannot be followed is bad input: the error names the
 * keys that set it, with their values (degrees as in the config), and
 * keeps the reason in the model's words. */
static fpm_status path_error(const fpm_model *m, double t, int chain, const char *why,
                             fpm_error *err)
{
  const fpm_params *p = &m->p;
  const double deg = 180.0 / FPM_PI;
  if (t == 0.0)
    return fpm_error_set(err, FPM_ERR_CONFIG, t, chain,
                         "trajectory.home_x = %g m, trajectory.home_y = %g m, "
                         "trajectory.home_phi_deg = %g: the home pose cannot be reached (%s); "
                         "change the home pose (or manipulator.link_length, rail_offset)",
                         p->home_x, p->home_y, p->home_phi * deg, why);
  return fpm_error_set(err, FPM_ERR_CONFIG, t, chain,
                       "trajectory.stroke = %g m, trajectory.direction_deg = %g (from home "
                       "(%g m, %g m, %g deg)): the desired path cannot be followed at t = %.6g "
                       "s of the move (%s); shorten the stroke or change its direction or the "
                       "home pose",
                       p->stroke, p->direction * deg, p->home_x, p->home_y, p->home_phi * deg, t,
                       why);
}

static fpm_status check_path(const fpm_model *m, fpm_error *err)
{
  /* The desired move must be reachable, before anything is integrated.
   * ρ_d(t) need not be monotone along the path (ρ = M − √(l² − S²) with
   * M, S linear in the pose), so sample it densely rather than at the ends
   * only. */
  enum { NPATH = 64 };
  for (int k = 0; k <= NPATH; k++) {
    double t = m->p.duration * k / NPATH, rho[3], rd[3];
    fpm_error why;
    char msg[FPM_ERRMSG_LEN / 2];
    if (fpm_model_desired_sliders(m, t, rho, rd, &why) != FPM_OK) {
      snprintf(msg, sizeof msg, "%.300s", why.msg);
      return path_error(m, t, why.chain, msg, err);
    }
    for (int i = 0; i < 3; i++)
      if (rho[i] < 0.0 || rho[i] > m->p.rail_stroke) {
        snprintf(msg, sizeof msg,
                 "chain %d: the desired pose at t = %g s needs slider position rho = %.6g m, "
                 "outside the rail stroke [0, %g] m of manipulator.rail_stroke",
                 i + 1, t, rho[i], m->p.rail_stroke);
        return path_error(m, t, i + 1, msg, err);
      }
  }
  return FPM_OK;
}

fpm_status fpm_model_create(const fpm_params *p, fpm_model **out, fpm_error *err)
{
  *out = NULL;
  fpm_status st = check_params(p, err);
  if (st != FPM_OK) return st;
  fpm_model *m = calloc(1, sizeof *m);
  if (!m) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory creating the model");
  m->p = *p;
  m->r = p->modes;
  m->n = 9 + 3 * m->r;
  m->l = p->link_length;
  m->rhoA = p->density * p->width * p->thickness;
  m->m = m->rhoA * m->l;
  m->EI = p->youngs_modulus * p->width * pow(p->thickness, 3) / 12.0;
  m->ms = p->slider_mass;
  m->mp = p->platform_mass;
  m->Ip = fpm_params_platform_inertia(p);
  m->R = p->platform_side / sqrt(3.0);
  for (int i = 0; i < 3; i++) {
    m->a[i][0] = cos(p->rail_angle[i]);
    m->a[i][1] = sin(p->rail_angle[i]);
    m->A[i][0] = -p->rail_offset * m->a[i][0];
    m->A[i][1] = -p->rail_offset * m->a[i][1];
    m->vertex[i][0] = cos(p->vertex_angle[i]);
    m->vertex[i][1] = sin(p->vertex_angle[i]);
  }
  fpm_mode_integrals_compute(p->gamma, m->r, &m->mi);
  double kscale = m->EI / (m->l * m->l * m->l);
  for (int j = 0; j < m->r; j++)
    for (int k = 0; k < m->r; k++)
      m->K[j][k] = kscale * m->mi.Khat[j][k];
  derive_pzt(m);
  fpm_servo_layout_init(m);
  st = check_path(m, err);
  if (st != FPM_OK) {
    free(m);
    return st;
  }
  *out = m;
  return FPM_OK;
}

void fpm_model_free(fpm_model *m)
{
  free(m);
}

const fpm_params *fpm_model_params(const fpm_model *m)
{
  return &m->p;
}
int fpm_model_modes(const fpm_model *m)
{
  return m->r;
}
int fpm_model_ncoords(const fpm_model *m)
{
  return m->n;
}
double fpm_model_circumradius(const fpm_model *m)
{
  return m->R;
}
const fpm_mode_integrals *fpm_model_mode_integrals(const fpm_model *m)
{
  return &m->mi;
}
double fpm_model_link_mass(const fpm_model *m)
{
  return m->m;
}
double fpm_model_link_EI(const fpm_model *m)
{
  return m->EI;
}

/* ---- kinematics -------------------------------------------------------- */

/* Relative size of √(l² + w² − S²)/l below which the two roots of Eq. (7)
 * merge: the link is perpendicular to its rail and ∂Γ/∂(ρ, β) is singular. */
#define SINGULAR_DET 1e-6

/* Eq. (7) for chain i at pose X (cos, sin of φ in cph, sph) with tip
 * deflection w: ρ, β (not computed where beta is NULL) and the
 * trigonometry of the chain's pose. */
static fpm_status chain_ik(const fpm_model *m, int i, const double X[3], double cph, double sph,
                           double w, double *rho, double *beta, fpm_chain_trig *tr, fpm_error *err)
{
  const double *v = m->vertex[i];
  double cth = v[0] * cph - v[1] * sph, sth = v[1] * cph + v[0] * sph; /* θ = φ_i + φ */
  double dx = X[0] + m->R * cth - m->A[i][0];
  double dy = X[1] + m->R * sth - m->A[i][1];
  double ca = m->a[i][0], sa = m->a[i][1];
  double M = dx * ca + dy * sa, S = dx * sa - dy * ca; /* Eq. (7) */
  double disc = m->l * m->l + w * w - S * S;
  if (!(disc >= 0.0))
    return fpm_error_set(err, FPM_ERR_NO_IK_ROOT, -1, i + 1,
                         "chain %d: Eq. (7) has no real root at pose (x, y, phi) = "
                         "(%.6g m, %.6g m, %.6g deg), tip deflection %.3g m "
                         "(l^2 + w^2 - S^2 = %.3g m^2)",
                         i + 1, X[0], X[1], X[2] * 180.0 / FPM_PI, w, disc);
  double sq = sqrt(disc);
  if (sq < SINGULAR_DET * m->l)
    return fpm_error_set(err, FPM_ERR_SINGULAR, -1, i + 1,
                         "chain %d: link %d is perpendicular to its rail at pose "
                         "(%.6g m, %.6g m, %.6g deg): the constraint Jacobian is singular",
                         i + 1, i + 1, X[0], X[1], X[2] * 180.0 / FPM_PI);
  *rho = M - sq;
  /* l b + w n = d − ρ a is (l, w) rotated by β: b = R(−γ) (qx, qy)/|q|,
   * tan γ = w/l. */
  double qx = dx - *rho * ca, qy = dy - *rho * sa;
  if (beta) *beta = atan2(qy, qx) - atan2(w, m->l);
  double bx = m->l * qx + w * qy, by = m->l * qy - w * qx, nb = 1.0 / sqrt(bx * bx + by * by);
  tr->cb = bx * nb;
  tr->sb = by * nb;
  tr->cth = cth;
  tr->sth = sth;
  return FPM_OK;
}

fpm_status fpm_model_inverse_kinematics(const fpm_model *m, const double X[3], const double w[3],
                                        double rho[3], double beta[3], fpm_error *err)
{
  double cph = cos(X[2]), sph = sin(X[2]);
  fpm_chain_trig tr;
  for (int i = 0; i < 3; i++) {
    fpm_status st = chain_ik(m, i, X, cph, sph, w[i], &rho[i], &beta[i], &tr, err);
    if (st != FPM_OK) return st;
  }
  return FPM_OK;
}

fpm_status fpm_model_complete_state_trig(const fpm_model *m, const double *z, const double *zdot,
                                         double *q, double *qdot, fpm_chain_trig tr[3],
                                         fpm_angles angles, fpm_error *err)
{
  static const double rest[3] = {0, 0, 0};
  const int r = m->r, nz = 3 + 3 * r;
  const double cph = cos(z[2]), sph = sin(z[2]);
  fpm_chain_trig own[3];
  if (!tr) tr = own;
  memcpy(q + 6, z, sizeof(double) * nz);
  if (qdot) {
    if (zdot)
      memcpy(qdot + 6, zdot, sizeof(double) * nz);
    else
      memset(qdot + 6, 0, sizeof(double) * nz);
  }
  for (int i = 0; i < 3; i++) {
    double w = 0.0, wd = 0.0;
    for (int j = 0; j < r; j++) {
      w += z[3 + i * r + j];
      wd += zdot ? zdot[3 + i * r + j] : 0.0;
    }
    double *beta = &q[FPM_Q_BETA(i)];
    if (angles == FPM_WITHOUT_ANGLES) {
      *beta = NAN;
      beta = NULL;
    }
    fpm_status st = chain_ik(m, i, z, cph, sph, w, &q[FPM_Q_RHO(i)], beta, &tr[i], err);
    if (st != FPM_OK) return st;
    if (!qdot) continue;
    /* Velocity constraint: a ρ̇ + k×(l b + w n) β̇ = v_C − ẇ n, solved with
     * the columns a_i and k×(l b + w n). */
    const double sb = tr[i].sb, cb = tr[i].cb, *zd = zdot ? zdot : rest;
    double v0 = zd[0] - zd[2] * m->R * tr[i].sth + wd * sb;
    double v1 = zd[1] + zd[2] * m->R * tr[i].cth - wd * cb;
    double a0 = m->a[i][0], a1 = m->a[i][1];
    double g0 = -m->l * sb - w * cb, g1 = m->l * cb - w * sb, det = a0 * g1 - a1 * g0;
    qdot[FPM_Q_RHO(i)] = (g1 * v0 - g0 * v1) / det;
    qdot[FPM_Q_BETA(i)] = (-a1 * v0 + a0 * v1) / det;
  }
  return FPM_OK;
}

fpm_status fpm_model_complete_state(const fpm_model *m, const double *z, const double *zdot,
                                    double *q, double *qdot, fpm_error *err)
{
  return fpm_model_complete_state_trig(m, z, zdot, q, qdot, NULL, FPM_WITH_ANGLES, err);
}

static void chain_terms_at(const fpm_model *m, int i, const double *q, const double *qd,
                           fpm_chain_state *s, fpm_chain_terms *ct)
{
  static const double zero3[3] = {0, 0, 0};
  fpm_chain_gather(m, i, q, qd, s);
  fpm_chain_constraint(m, i, s, q + 6, qd ? qd + 6 : zero3, ct);
}

void fpm_model_constraints(const fpm_model *m, const double *q, double g[6])
{
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s;
    fpm_chain_terms ct;
    chain_terms_at(m, i, q, NULL, &s, &ct);
    g[2 * i] = ct.gam[0];
    g[2 * i + 1] = ct.gam[1];
  }
}

void fpm_model_constraint_jacobian(const fpm_model *m, const double *q, double *G)
{
  const int n = m->n;
  memset(G, 0, sizeof(double) * 6 * n);
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s;
    fpm_chain_terms ct;
    chain_terms_at(m, i, q, NULL, &s, &ct);
    for (int row = 0; row < 2; row++) {
      double *Gr = G + (2 * i + row) * n;
      for (int c = 0; c < ct.nc; c++)
        Gr[fpm_chain_col(m, i, c)] = ct.Gu[row * ct.nc + c];
      for (int k = 0; k < 3; k++)
        Gr[6 + k] = ct.GX[row * 3 + k];
    }
  }
}

void fpm_model_constraint_bias(const fpm_model *m, const double *q, const double *qdot, double b[6])
{
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s;
    fpm_chain_terms ct;
    chain_terms_at(m, i, q, qdot, &s, &ct);
    b[2 * i] = ct.bias[0];
    b[2 * i + 1] = ct.bias[1];
  }
}

/* ---- energies and equations of motion ---------------------------------- */

void fpm_model_mass_matrix(const fpm_model *m, const double *q, double *M)
{
  const int n = m->n;
  memset(M, 0, sizeof(double) * n * n);
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s;
    double Mc[FPM_NC_MAX * FPM_NC_MAX];
    int nc = 2 + m->r;
    fpm_chain_gather(m, i, q, NULL, &s);
    fpm_chain_mass(m, i, &s, Mc);
    for (int a = 0; a < nc; a++)
      for (int b = 0; b < nc; b++)
        M[fpm_chain_col(m, i, a) * n + fpm_chain_col(m, i, b)] = Mc[a * nc + b];
  }
  M[6 * n + 6] = m->mp; /* Eq. (21) */
  M[7 * n + 7] = m->mp;
  M[8 * n + 8] = m->Ip;
}

void fpm_model_velocity_terms(const fpm_model *m, const double *q, const double *qdot, double *h)
{
  memset(h, 0, sizeof(double) * m->n);
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s;
    double hc[FPM_NC_MAX];
    fpm_chain_gather(m, i, q, qdot, &s);
    fpm_chain_velocity_terms(m, i, &s, hc);
    for (int c = 0; c < 2 + m->r; c++)
      h[fpm_chain_col(m, i, c)] = hc[c];
  }
}

void fpm_model_elastic_forces(const fpm_model *m, const double *q, double *k)
{
  const int r = m->r;
  memset(k, 0, sizeof(double) * m->n);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < r; j++)
      for (int l = 0; l < r; l++)
        k[FPM_Q_ETA(r, i, j)] += m->K[j][l] * q[FPM_Q_ETA(r, i, l)];
}

double fpm_model_kinetic_energy(const fpm_model *m, const double *q, const double *qdot)
{
  /* T = ½ q̇ᵀ M q̇, chain by chain (Eq. 16) plus the platform. */
  double T = 0.5 * (m->mp * (qdot[6] * qdot[6] + qdot[7] * qdot[7]) + m->Ip * qdot[8] * qdot[8]);
  const int nc = 2 + m->r;
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s;
    double Mc[FPM_NC_MAX * FPM_NC_MAX];
    fpm_chain_gather(m, i, q, qdot, &s);
    fpm_chain_mass(m, i, &s, Mc);
    for (int a = 0; a < nc; a++)
      for (int b = 0; b < nc; b++)
        T += 0.5 * s.ud[a] * Mc[a * nc + b] * s.ud[b];
  }
  return T;
}

double fpm_model_strain_energy(const fpm_model *m, const double *q)
{
  double k[9 + 3 * FPM_MAX_MODES], V = 0.0;
  fpm_model_elastic_forces(m, q, k);
  for (int c = 9; c < m->n; c++)
    V += 0.5 * q[c] * k[c];
  return V;
}

/* ---- move, servo and PZT ----------------------------------------------- */

void fpm_model_desired_pose(const fpm_model *m, double t, double X[3], double Xdot[3])
{
  /* Eq. (35) along the configured direction. */
  const fpm_params *p = &m->p;
  double s = p->stroke, sd = 0.0;
  if (t <= 0.0) {
    s = 0.0;
  } else if (t < p->duration) {
    double w = 2.0 * FPM_PI / p->duration;
    s = p->stroke * (t / p->duration - sin(w * t) / (2.0 * FPM_PI));
    sd = p->stroke / p->duration * (1.0 - cos(w * t));
  }
  double cd = cos(p->direction), sdn = sin(p->direction);
  X[0] = p->home_x + s * cd;
  X[1] = p->home_y + s * sdn;
  X[2] = p->home_phi;
  Xdot[0] = sd * cd;
  Xdot[1] = sd * sdn;
  Xdot[2] = 0.0;
}

int fpm_model_same_desired_pose(const fpm_model *m, double t1, double t2)
{
  /* The cases of fpm_model_desired_pose: s = 0 and ṡ = 0 for t <= 0;
   * s = stroke and ṡ = 0 for t >= duration where t > 0. */
  if (t1 == t2) return 1;
  if (t1 <= 0.0 && t2 <= 0.0) return 1;
  const double T = m->p.duration;
  return t1 > 0.0 && t2 > 0.0 && t1 >= T && t2 >= T;
}

fpm_status fpm_model_desired_sliders(const fpm_model *m, double t, double rho[3], double rhodot[3],
                                     fpm_error *err)
{
  /* Rigid inverse kinematics (w = 0) of the desired pose (Eqs. 7 and 9). */
  double X[3], Xd[3], z[3 + 3 * FPM_MAX_MODES] = {0}, zd[3 + 3 * FPM_MAX_MODES] = {0};
  double q[9 + 3 * FPM_MAX_MODES], qd[9 + 3 * FPM_MAX_MODES];
  fpm_model_desired_pose(m, t, X, Xd);
  memcpy(z, X, sizeof X);
  memcpy(zd, Xd, sizeof Xd);
  /* ρ and ρ̇ alone: the angles β are not needed */
  fpm_status st = fpm_model_complete_state_trig(m, z, zd, q, qd, NULL, FPM_WITHOUT_ANGLES, err);
  if (st != FPM_OK) {
    if (err) {
      err->t = t;
      size_t len = strlen(err->msg);
      snprintf(err->msg + len, sizeof err->msg - len, " (desired pose at t = %g s)", t);
    }
    return st;
  }
  for (int i = 0; i < 3; i++) {
    rho[i] = q[FPM_Q_RHO(i)];
    rhodot[i] = qd[FPM_Q_RHO(i)];
  }
  return FPM_OK;
}

void fpm_inputs_eval(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                     const double *q, const double *qd, fpm_inputs *u)
{
  for (int i = 0; i < 3; i++) {
    /* Eq. (31) with the sign corrected (docs/model.md §3). */
    u->F[i] = m->p.kp * (rho_d[i] - q[FPM_Q_RHO(i)]) + m->p.kd * (rhod_d[i] - qd[FPM_Q_RHO(i)]);
    fpm_chain_state s;
    fpm_chain_gather(m, i, q, qd, &s);
    double V = m->p.pzt_enabled ? fpm_chain_pzt_voltage_raw(m, &s) : 0.0;
    u->V_cmd[i] = V;
    u->saturated[i] = 0;
    if (m->p.saturate && fabs(V) > m->p.v_max) {
      V = copysign(m->p.v_max, V);
      u->saturated[i] = 1;
    }
    u->V[i] = V;
    u->F_cmd[i] = u->F_bar[i] = u->F[i];
    u->force_saturated[i] = 0;
    u->F_rail[i] = 0.0;
  }
}

fpm_status fpm_model_inputs(const fpm_model *m, double t, const double *q, const double *qdot,
                            fpm_inputs *u, fpm_error *err)
{
  double rd[3], rdd[3];
  fpm_status st = fpm_model_desired_sliders(m, t, rd, rdd, err);
  if (st == FPM_OK) fpm_inputs_eval(m, rd, rdd, q, qdot, u);
  return st;
}

void fpm_model_generalized_forces(const fpm_model *m, const fpm_inputs *u, double *Q)
{
  memset(Q, 0, sizeof(double) * m->n);
  for (int i = 0; i < 3; i++) {
    Q[FPM_Q_RHO(i)] = u->F[i];     /* Eq. (25) */
    for (int j = 0; j < m->r; j++) /* Eq. (33) */
      Q[FPM_Q_ETA(m->r, i, j)] = m->c_pzt * u->V[i] * m->ddpsi[j];
  }
}

double fpm_model_input_power(const fpm_model *m, const fpm_inputs *u, const double *qdot)
{
  double Q[9 + 3 * FPM_MAX_MODES], P = 0.0;
  fpm_model_generalized_forces(m, u, Q);
  for (int c = 0; c < m->n; c++)
    P += Q[c] * qdot[c];
  return P;
}

double fpm_model_sign_condition(const fpm_model *m, int j, double a1, double a2)
{
  /* Eq. (34) */
  double d1[4], d2[4], g = fpm_gamma(m->p.gamma, j);
  fpm_shape(g, a1 / m->l, d1);
  fpm_shape(g, a2 / m->l, d2);
  return (d2[0] - d1[0]) * (d2[1] - d1[1]) / m->l;
}
