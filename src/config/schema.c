/* schema.c — the key table of the config and the strict scalar rules.
 *
 * A number is a plain (unquoted) YAML scalar in decimal notation that strtod
 * consumes completely and that is finite: no quotes, nan, inf, hex, octal-
 * looking leading zeros (010), underscores or trailing garbage (12abc).  An
 * integer is a decimal integer without fraction or exponent.  A boolean is
 * exactly true or false.  These rules are stricter than YAML 1.1 on purpose:
 * a config value that could be read two ways is an error, not a guess.
 */
#include "flexpm/schema.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/numbers.h"

/* Degrees in YAML, radians in fpm_params.  The same factor converts both
 * ways (fpm_key_store and fpm_key_print), which the round trip relies on. */
#define DEG (FPM_PI / 180.0)

/* ---- enum fields: choice index <-> C enum ------------------------------ */

static const char *const ke_choices[] = {"paper", "full", NULL};
static const char *const gamma_choices[] = {"paper", "exact", NULL};
static const char *const form_choices[] = {"embedded", "multipliers", NULL};

static int ke_get(const fpm_params *p)
{
  return p->kinetic_energy == FPM_KE_PAPER ? 0 : p->kinetic_energy == FPM_KE_FULL ? 1 : -1;
}
static void ke_set(fpm_params *p, int c)
{
  p->kinetic_energy = c == 1 ? FPM_KE_FULL : FPM_KE_PAPER;
}
static int gamma_get(const fpm_params *p)
{
  return p->gamma == FPM_GAMMA_PAPER ? 0 : p->gamma == FPM_GAMMA_EXACT ? 1 : -1;
}
static void gamma_set(fpm_params *p, int c)
{
  p->gamma = c == 1 ? FPM_GAMMA_EXACT : FPM_GAMMA_PAPER;
}
static int form_get(const fpm_params *p)
{
  return p->formulation == FPM_FORM_EMBEDDED ? 0 : p->formulation == FPM_FORM_MULTIPLIERS ? 1 : -1;
}
static void form_set(fpm_params *p, int c)
{
  p->formulation = c == 1 ? FPM_FORM_MULTIPLIERS : FPM_FORM_EMBEDDED;
}

/* ---- the table --------------------------------------------------------- */

/* The macros and rows of the table are aligned by hand. */
/* clang-format off */
#define F(field) offsetof(fpm_params, field)
#define NONE {FPM_BD_NONE, 0.0}
#define GT(x) {FPM_BD_EXCL, x}
#define GE(x) {FPM_BD_INCL, x}
#define LE(x) {FPM_BD_INCL, x}

#define NUM(sec, nm, fld, lo_, hi_, un, df, hp)                              \
  {.section = sec, .name = nm, .type = FPM_KT_NUMBER, .offset = F(fld),      \
   .lo = lo_, .hi = hi_, .scale = 1.0, .unit = un, .def = df, .help = hp}
#define ANGLE(sec, nm, fld, hp)                                              \
  {.section = sec, .name = nm, .type = FPM_KT_NUMBER, .offset = F(fld),      \
   .lo = NONE, .hi = NONE, .scale = DEG, .unit = "deg", .help = hp}
#define ANGLE3(sec, nm, fld, hp)                                             \
  {.section = sec, .name = nm, .type = FPM_KT_NUMBER3, .offset = F(fld),     \
   .lo = NONE, .hi = NONE, .scale = DEG, .unit = "deg", .help = hp}
#define INTEGER(sec, nm, type_, fld, lo_, hi_, df, hp)                        \
  {.section = sec, .name = nm, .type = type_, .offset = F(fld), .lo = lo_,   \
   .hi = hi_, .scale = 1.0, .unit = "", .def = df, .help = hp}
#define BOOL(sec, nm, fld, df, hp)                                           \
  {.section = sec, .name = nm, .type = FPM_KT_BOOL, .offset = F(fld),        \
   .scale = 1.0, .unit = "", .def = df, .help = hp}
/* A key of the servo as built (docs/servo.md §6): written only when set. */
#define SERVO(sec, nm, fld, lo_, hi_, un, df, hp)                            \
  {.section = sec, .name = nm, .type = FPM_KT_NUMBER, .offset = F(fld),      \
   .lo = lo_, .hi = hi_, .scale = 1.0, .unit = un, .def = df, .help = hp,    \
   .optional = 1}
#define ENUM(sec, nm, ch, get, set, hp)                                      \
  {.section = sec, .name = nm, .type = FPM_KT_ENUM, .scale = 1.0,            \
   .unit = "", .choices = ch, .get_enum = get, .set_enum = set, .help = hp}

const char *const fpm_sections[FPM_NSECTIONS + 1] = {"manipulator", "link", "model", "control",
                                    "pzt", "trajectory", "simulation",
                                    "metrics", NULL};

const fpm_key fpm_keys[] = {
  ANGLE3("manipulator", "rail_angles_deg", rail_angle,
         "rail direction angles alpha_i (Table I)"),
  NUM("manipulator", "rail_offset", rail_offset, GT(0), NONE, "m", NULL,
      "distance D of the rail start points A_i = -D a_i (docs/model.md §1)"),
  NUM("manipulator", "rail_stroke", rail_stroke, GT(0), NONE, "m", NULL,
      "usable slider travel, rho_i in [0, rail_stroke] (Table I)"),
  NUM("manipulator", "link_length", link_length, GT(0), NONE, "m", NULL,
      "link length l (Table I)"),
  NUM("manipulator", "platform_side", platform_side, GT(0), NONE, "m", NULL,
      "side s of the triangular platform (Table I)"),
  ANGLE3("manipulator", "platform_vertex_angles_deg", vertex_angle,
         "vertex angles phi_i in the platform frame (docs/model.md §1)"),
  NUM("manipulator", "slider_mass", slider_mass, GT(0), NONE, "kg", NULL,
      "slider mass m_s (Table II)"),
  NUM("manipulator", "platform_mass", platform_mass, GT(0), NONE, "kg", NULL,
      "platform mass m_p (Table II)"),
  {.section = "manipulator", .name = "platform_inertia",
   .type = FPM_KT_AUTO_NUMBER, .offset = F(platform_inertia),
   .flag_offset = F(platform_inertia_auto), .lo = GT(0), .hi = NONE,
   .scale = 1.0, .unit = "kg m^2", .def = "auto",
   .help = "platform inertia I_p; auto = m_p s^2/12, thin plate (docs/model.md §2)"},
  SERVO("manipulator", "rail_friction_coulomb", friction_coulomb, GE(0), NONE, "N", "0",
        "Coulomb rail friction F_c, smoothed by tanh (docs/servo.md §2)"),
  SERVO("manipulator", "rail_friction_viscous", friction_viscous, GE(0), NONE, "N s/m", "0",
        "viscous rail friction c_v (docs/servo.md §2)"),
  SERVO("manipulator", "rail_friction_velocity", friction_velocity, GT(0), NONE, "m/s",
        "1e-3", "smoothing velocity v_s of the Coulomb term (docs/servo.md §2)"),
  {.section = "manipulator", .name = "slider_disturbance", .type = FPM_KT_NUMBER_OR3,
   .offset = F(slider_disturbance), .lo = NONE, .hi = NONE, .scale = 1.0, .unit = "N",
   .def = "0", .optional = 1,
   .help = "constant force F_d along each rail, one number or 3 (docs/servo.md §2)"},

  {.section = "link", .name = "material", .type = FPM_KT_LABEL,
   .offset = F(material), .size = sizeof(((fpm_params *)0)->material),
   .scale = 1.0, .unit = "", .def = "custom",
   .help = "entry of configs/materials.yaml (sets density, E, yield) or custom"},
  NUM("link", "density", density, GT(0), NONE, "kg/m^3", NULL,
      "link density (Table II)"),
  NUM("link", "youngs_modulus", youngs_modulus, GT(0), NONE, "Pa", NULL,
      "Young's modulus E of the link (Table II)"),
  NUM("link", "yield_strength", yield_strength, GT(0), NONE, "Pa", "276e6",
      "for the stress constraint of design problems, not the dynamics"),
  NUM("link", "width", width, GT(0), NONE, "m", NULL,
      "cross-section width b (Table II)"),
  NUM("link", "thickness", thickness, GT(0), NONE, "m", NULL,
      "cross-section thickness h (Table II)"),

  INTEGER("model", "modes", FPM_KT_INT, modes, GE(0), LE(FPM_MAX_MODES), NULL,
          "assumed modes r per link, 0 = rigid links (docs/model.md §2)"),
  ENUM("model", "kinetic_energy", ke_choices, ke_get, ke_set,
       "paper: Eq. (16) as printed; full: with the -w beta' b_i term"),
  ENUM("model", "gamma", gamma_choices, gamma_get, gamma_set,
       "paper: (j + 1/4) pi; exact: roots of tan g = tanh g, Eq. (14)"),
  ENUM("model", "formulation", form_choices, form_get, form_set,
       "embedded: independent coordinates; multipliers: Eq. (18)"),
  NUM("model", "baumgarte", baumgarte, GE(0), NONE, "1/s", "0",
      "constraint stabilization rate, multipliers only (docs/model.md §6)"),

  NUM("control", "kp", kp, GE(0), NONE, "N/m", NULL,
      "PD gain k_p, Eq. (31) (Table III)"),
  NUM("control", "kd", kd, GE(0), NONE, "N s/m", NULL,
      "PD gain k_d, Eq. (31) (Table III)"),
  SERVO("control", "ki", ki, GE(0), NONE, "N/(m s)", "0",
        "integral gain k_i (docs/servo.md §1)"),
  SERVO("control", "derivative_filter_tau", tau_f, GE(0), NONE, "s", "0",
        "time constant tau_f of the derivative filter, 0 = ideal (docs/servo.md §1)"),
  {.section = "control", .name = "force_max", .type = FPM_KT_AUTO_NUMBER,
   .offset = F(force_max), .flag_offset = F(force_unlimited), .word = "none",
   .lo = GT(0), .hi = NONE, .scale = 1.0, .unit = "N", .def = "none", .optional = 1,
   .help = "drive force limit F_max after the loop delay, none = no limit (docs/servo.md §1)"},
  SERVO("control", "loop_delay", loop_delay, GE(0), NONE, "s", "0",
        "loop delay T, a Pade approximant (docs/servo.md §1)"),
  {.section = "control", .name = "delay_pade_order", .type = FPM_KT_INT,
   .offset = F(pade_order), .lo = GE(1), .hi = LE(3), .scale = 1.0, .unit = "",
   .def = "2", .optional = 1, .help = "order N of the Pade approximant of the delay"},
  SERVO("control", "actuator_tau", tau_a, GE(0), NONE, "s", "0",
        "current-loop lag tau_a, 0 = instantaneous (docs/servo.md §1)"),
  SERVO("control", "sample_rate", sample_rate, GE(0), NONE, "Hz", "0",
        "rate f_s of the sampled controller, 0 = continuous (docs/servo.md §4)"),

  BOOL("pzt", "enabled", pzt_enabled, NULL,
       "L-type PZT feedback on each link, Eq. (32) (docs/model.md §3)"),
  NUM("pzt", "kf", kf, GE(0), NONE, "V s/m", NULL,
      "feedback gain k_f, Eq. (32) (Table III)"),
  NUM("pzt", "a1", a1, GE(0), NONE, "m", NULL,
      "patch start, from B_i (docs/model.md §3)"),
  NUM("pzt", "a2", a2, GT(0), NONE, "m", NULL,
      "patch end, from B_i (docs/model.md §3)"),
  NUM("pzt", "v_max", v_max, GT(0), NONE, "V", NULL,
      "voltage limit V_max (docs/model.md §3)"),
  BOOL("pzt", "saturate", saturate, "true",
       "clamp the voltage to +-v_max (docs/model.md §3)"),
  NUM("pzt", "youngs_modulus", pzt_youngs_modulus, GT(0), NONE, "Pa", NULL,
      "Young's modulus E_p of the patch (Table II)"),
  NUM("pzt", "d31", d31, GT(0), NONE, "m/V", NULL,
      "piezoelectric constant d_31 (Table II)"),
  NUM("pzt", "width", pzt_width, GT(0), NONE, "m", NULL,
      "patch width b_p (Table II)"),
  NUM("pzt", "thickness", pzt_thickness, GT(0), NONE, "m", NULL,
      "patch thickness t_p (Table II)"),
  NUM("pzt", "density", pzt_density, GT(0), NONE, "kg/m^3", "7800",
      "patch density, counted in the moving mass only (PZT ceramic)"),
  SERVO("pzt", "amplifier_tau", tau_v, GE(0), NONE, "s", "0",
        "lag tau_v of the PZT amplifier, 0 = ideal (docs/servo.md §3)"),

  NUM("trajectory", "home_x", home_x, NONE, NONE, "m", NULL,
      "home position x_p (docs/model.md §1)"),
  NUM("trajectory", "home_y", home_y, NONE, NONE, "m", NULL,
      "home position y_p (docs/model.md §1)"),
  ANGLE("trajectory", "home_phi_deg", home_phi,
        "home orientation phi (docs/model.md §1)"),
  NUM("trajectory", "stroke", stroke, GT(0), NONE, "m", NULL,
      "length x_f of the move, Eq. (35) (docs/model.md §4)"),
  NUM("trajectory", "duration", duration, GE(1e-6), LE(1e3), "s", NULL,
      "duration t_f of the move, Eq. (35) (docs/model.md §4)"),
  ANGLE("trajectory", "direction_deg", direction,
        "direction of the move from the X axis (docs/model.md §4)"),

  NUM("simulation", "horizon", horizon, GE(1e-6), LE(1e4), "s", NULL,
      "simulated time (docs/model.md §4)"),
  NUM("simulation", "rtol", rtol, GE(1e-15), LE(0.1), "", NULL,
      "relative tolerance of the integrator"),
  NUM("simulation", "atol", atol, GE(1e-30), LE(1), "", NULL,
      "absolute tolerance of the integrator"),
  NUM("simulation", "output_dt", output_dt, GE(1e-12), NONE, "s", NULL,
      "interval of the output samples"),
  INTEGER("simulation", "max_steps", FPM_KT_LONG, max_steps, GT(0), NONE,
          "100000", "integrator steps allowed per output interval"),

  NUM("metrics", "settle_band", settle_band, GT(0), NONE, "m", NULL,
      "settling band on |e_x|, |e_y|, R |e_phi| (docs/model.md §4)"),
  NUM("metrics", "ks_rho", ks_rho, GT(0), NONE, "", "400",
      "sharpness of the KS peak aggregates, relative to each reference"),
  NUM("metrics", "force_ref", force_ref, GT(0), NONE, "N", "100",
      "force scale of the KS peak-force aggregate"),
  NUM("metrics", "stress_ref", stress_ref, GT(0), NONE, "Pa", "100e6",
      "stress scale of the KS peak-stress aggregate"),
  NUM("metrics", "deflection_ref", deflection_ref, GT(0), NONE, "m", "1e-3",
      "deflection scale of the KS peak-deflection aggregate"),
};
/* clang-format on */

/* ---- lookup ------------------------------------------------------------ */

int fpm_section_find(const char *section)
{
  int i;
  for (i = 0; fpm_sections[i]; i++)
    if (strcmp(fpm_sections[i], section) == 0) return i;
  return -1;
}

int fpm_key_find(const char *section, const char *name)
{
  int i;
  for (i = 0; i < FPM_NKEYS; i++)
    if (strcmp(fpm_keys[i].section, section) == 0 && strcmp(fpm_keys[i].name, name) == 0) return i;
  return -1;
}

/* Append S to the NUL-terminated string in BUF, truncating. */
static void cat(char *buf, size_t size, const char *s)
{
  size_t n = strlen(buf);
  if (n + 1 < size) snprintf(buf + n, size - n, "%s", s);
}

void fpm_section_names(char *buf, size_t size)
{
  int i;
  buf[0] = '\0';
  for (i = 0; fpm_sections[i]; i++) {
    if (i) cat(buf, size, ", ");
    cat(buf, size, fpm_sections[i]);
  }
}

void fpm_section_keys(const char *section, char *buf, size_t size)
{
  int i, first = 1;
  buf[0] = '\0';
  for (i = 0; i < FPM_NKEYS; i++) {
    if (strcmp(fpm_keys[i].section, section) != 0) continue;
    if (!first) cat(buf, size, ", ");
    cat(buf, size, fpm_keys[i].name);
    first = 0;
  }
}

/* ---- descriptions ------------------------------------------------------ */

static void cat_bound(char *buf, size_t size, const char *op, double v)
{
  char t[64];
  snprintf(t, sizeof t, " %s %.15g", op, v); /* bounds are short literals */
  cat(buf, size, t);
}

/* "number > 0 [m]" / "numbers > 0 [m]" / "finite number [deg]": the
 * number phrase without article. */
static void number_phrase(const fpm_key *k, int plural, char *buf, size_t size)
{
  int bounded = k->lo.kind != FPM_BD_NONE || k->hi.kind != FPM_BD_NONE;
  snprintf(buf, size, "%s%s", bounded ? "" : "finite ", plural ? "numbers" : "number");
  if (k->lo.kind != FPM_BD_NONE)
    cat_bound(buf, size, k->lo.kind == FPM_BD_EXCL ? ">" : ">=", k->lo.value);
  if (k->lo.kind != FPM_BD_NONE && k->hi.kind != FPM_BD_NONE) cat(buf, size, " and");
  if (k->hi.kind != FPM_BD_NONE)
    cat_bound(buf, size, k->hi.kind == FPM_BD_EXCL ? "<" : "<=", k->hi.value);
  if (k->unit[0]) {
    cat(buf, size, " [");
    cat(buf, size, k->unit);
    cat(buf, size, "]");
  }
}

static void integer_phrase(const fpm_key *k, char *buf, size_t size)
{
  if (k->lo.kind == FPM_BD_INCL && k->hi.kind == FPM_BD_INCL) {
    snprintf(buf, size, "an integer from %.15g to %.15g", k->lo.value, k->hi.value);
    return;
  }
  snprintf(buf, size, "an integer");
  if (k->lo.kind != FPM_BD_NONE)
    cat_bound(buf, size, k->lo.kind == FPM_BD_EXCL ? ">" : ">=", k->lo.value);
  if (k->hi.kind != FPM_BD_NONE)
    cat_bound(buf, size, k->hi.kind == FPM_BD_EXCL ? "<" : "<=", k->hi.value);
}

void fpm_key_describe(const fpm_key *k, char *buf, size_t size)
{
  char num[128];
  int i;
  switch (k->type) {
  case FPM_KT_NUMBER:
    number_phrase(k, 0, num, sizeof num);
    snprintf(buf, size, "a %s", num);
    break;
  case FPM_KT_NUMBER3:
    number_phrase(k, 1, num, sizeof num);
    snprintf(buf, size, "a sequence of 3 %s", num);
    break;
  case FPM_KT_AUTO_NUMBER:
    number_phrase(k, 0, num, sizeof num);
    snprintf(buf, size, "a %s or %s", num, k->word ? k->word : "auto");
    break;
  case FPM_KT_NUMBER_OR3:
    number_phrase(k, 0, num, sizeof num);
    snprintf(buf, size, "a %s or a sequence of 3", num);
    break;
  case FPM_KT_INT:
  case FPM_KT_LONG: integer_phrase(k, buf, size); break;
  case FPM_KT_BOOL: snprintf(buf, size, "true or false"); break;
  case FPM_KT_ENUM:
    snprintf(buf, size, "one of: ");
    for (i = 0; k->choices[i]; i++) {
      if (i) cat(buf, size, ", ");
      cat(buf, size, k->choices[i]);
    }
    break;
  case FPM_KT_LABEL:
    snprintf(buf, size, "a label of 1 to %zu bytes without control characters", k->size - 1);
    break;
  }
}

/* ---- strict scalars ---------------------------------------------------- */

static int is_digit(char c)
{
  return c >= '0' && c <= '9';
}

/* [+-]? (0 | [1-9][0-9]*)? (. [0-9]*)? ([eE] [+-]? [0-9]+)?, at least one
 * mantissa digit, and nothing else (LEN also catches inner NULs). */
static int number_syntax(const char *s, size_t len)
{
  const char *p = s;
  int digits = 0;
  if (*p == '+' || *p == '-') p++;
  if (p[0] == '0' && is_digit(p[1])) return 0;
  for (; is_digit(*p); p++)
    digits++;
  if (*p == '.')
    for (p++; is_digit(*p); p++)
      digits++;
  if (!digits) return 0;
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-') p++;
    if (!is_digit(*p)) return 0;
    while (is_digit(*p))
      p++;
  }
  return *p == '\0' && (size_t)(p - s) == len;
}

/* [+-]? (0 | [1-9][0-9]*) and nothing else. */
static int integer_syntax(const char *s, size_t len)
{
  const char *p = s;
  if (*p == '+' || *p == '-') p++;
  if (!is_digit(*p)) return 0;
  if (p[0] == '0' && p[1] != '\0') return 0;
  while (is_digit(*p))
    p++;
  return *p == '\0' && (size_t)(p - s) == len;
}

static int is_plain(const fpm_ynode *v)
{
  return v->kind == FPM_YSCALAR && v->style == FPM_YPLAIN;
}

/* A plain scalar that is exactly the word W. */
static int is_word(const fpm_ynode *v, const char *w)
{
  return is_plain(v) && v->len == strlen(w) && strcmp(v->text, w) == 0;
}

/* strtod reads the decimal point of the C locale, which flexpm never
 * changes.  Overflow (1e999) gives +-inf and is rejected; underflow to a
 * subnormal or zero is accepted, so that any double printed by
 * fpm_key_print reads back. */
static int scalar_number(const fpm_ynode *v, double *x)
{
  char *end;
  if (!is_plain(v) || !number_syntax(v->text, v->len)) return 0;
  *x = strtod(v->text, &end);
  return *end == '\0' && isfinite(*x);
}

static int scalar_long(const fpm_ynode *v, long *x)
{
  char *end;
  if (!is_plain(v) || !integer_syntax(v->text, v->len)) return 0;
  errno = 0;
  *x = strtol(v->text, &end, 10);
  return *end == '\0' && errno != ERANGE;
}

int fpm_scalar_number(const fpm_ynode *v, double *x)
{
  return scalar_number(v, x);
}

int fpm_scalar_long(const fpm_ynode *v, long *x)
{
  return scalar_long(v, x);
}

static int in_bounds(const fpm_key *k, double x)
{
  if (k->lo.kind == FPM_BD_INCL && !(x >= k->lo.value)) return 0;
  if (k->lo.kind == FPM_BD_EXCL && !(x > k->lo.value)) return 0;
  if (k->hi.kind == FPM_BD_INCL && !(x <= k->hi.value)) return 0;
  if (k->hi.kind == FPM_BD_EXCL && !(x < k->hi.value)) return 0;
  return 1;
}

/* ---- store ------------------------------------------------------------- */

/* "LOC: section.key: expected WHAT, got VALUE"; ITEM > 0 names a sequence
 * item (1-based, as a reader counts). */
static fpm_status bad_value(const fpm_key *k, const fpm_ynode *v, int item, fpm_error *err)
{
  char loc[FPM_YESC_LEN], what[256], got[FPM_YESC_LEN], num[128];
  fpm_yloc(v, loc, sizeof loc);
  fpm_ydescribe(v, got, sizeof got);
  if (item) {
    number_phrase(k, 0, num, sizeof num);
    snprintf(what, sizeof what, "a %s", num);
    return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0, "%s: %s.%s (item %d): expected %s, got %s",
                         loc, k->section, k->name, item, what, got);
  }
  fpm_key_describe(k, what, sizeof what);
  return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0, "%s: %s.%s: expected %s, got %s", loc,
                       k->section, k->name, what, got);
}

static fpm_status store_number3(const fpm_key *k, const fpm_ynode *v, double *dst, fpm_error *err)
{
  double x[3];
  int i;
  if (v->kind != FPM_YSEQ || v->n != 3) return bad_value(k, v, 0, err);
  for (i = 0; i < 3; i++)
    if (!scalar_number(v->item[i], &x[i]) || !in_bounds(k, x[i]))
      return bad_value(k, v->item[i], i + 1, err);
  for (i = 0; i < 3; i++)
    dst[i] = x[i] * k->scale;
  return FPM_OK;
}

static fpm_status store_label(const fpm_key *k, const fpm_ynode *v, char *dst, fpm_error *err)
{
  size_t i;
  if (v->kind != FPM_YSCALAR || v->len == 0 || v->len >= k->size) return bad_value(k, v, 0, err);
  for (i = 0; i < v->len; i++) {
    unsigned char c = (unsigned char)v->text[i];
    if (c < 0x20 || c == 0x7f) return bad_value(k, v, 0, err);
  }
  memcpy(dst, v->text, v->len + 1);
  return FPM_OK;
}

static fpm_status store_enum(const fpm_key *k, const fpm_ynode *v, fpm_params *p, fpm_error *err)
{
  int i;
  if (v->kind == FPM_YSCALAR && v->style != FPM_YBLOCK)
    for (i = 0; k->choices[i]; i++)
      if (strcmp(v->text, k->choices[i]) == 0 && strlen(k->choices[i]) == v->len) {
        k->set_enum(p, i);
        return FPM_OK;
      }
  return bad_value(k, v, 0, err);
}

static fpm_status store_integer(const fpm_key *k, const fpm_ynode *v, void *dst, fpm_error *err)
{
  long x;
  if (!scalar_long(v, &x) || !in_bounds(k, (double)x) ||
      (k->type == FPM_KT_INT && (x < INT_MIN || x > INT_MAX)))
    return bad_value(k, v, 0, err);
  if (k->type == FPM_KT_INT)
    *(int *)dst = (int)x;
  else
    *(long *)dst = x;
  return FPM_OK;
}

fpm_status fpm_key_store(const fpm_key *k, const fpm_ynode *v, fpm_params *p, fpm_error *err)
{
  char *base = (char *)p;
  double x;
  switch (k->type) {
  case FPM_KT_NUMBER:
    if (!scalar_number(v, &x) || !in_bounds(k, x)) return bad_value(k, v, 0, err);
    *(double *)(base + k->offset) = x * k->scale;
    return FPM_OK;
  case FPM_KT_NUMBER3: return store_number3(k, v, (double *)(base + k->offset), err);
  case FPM_KT_NUMBER_OR3:
    if (v->kind == FPM_YSEQ) return store_number3(k, v, (double *)(base + k->offset), err);
    if (!scalar_number(v, &x) || !in_bounds(k, x)) return bad_value(k, v, 0, err);
    for (int i = 0; i < 3; i++)
      ((double *)(base + k->offset))[i] = x * k->scale;
    return FPM_OK;
  case FPM_KT_AUTO_NUMBER:
    if (is_word(v, k->word ? k->word : "auto")) {
      *(double *)(base + k->offset) = 0.0; /* unused when auto */
      *(int *)(base + k->flag_offset) = 1;
      return FPM_OK;
    }
    if (!scalar_number(v, &x) || !in_bounds(k, x)) return bad_value(k, v, 0, err);
    *(double *)(base + k->offset) = x * k->scale;
    *(int *)(base + k->flag_offset) = 0;
    return FPM_OK;
  case FPM_KT_INT:
  case FPM_KT_LONG: return store_integer(k, v, base + k->offset, err);
  case FPM_KT_BOOL:
    if (is_word(v, "true") || is_word(v, "false")) {
      *(int *)(base + k->offset) = is_word(v, "true");
      return FPM_OK;
    }
    return bad_value(k, v, 0, err);
  case FPM_KT_ENUM: return store_enum(k, v, p, err);
  case FPM_KT_LABEL: return store_label(k, v, base + k->offset, err);
  }
  return bad_value(k, v, 0, err);
}

/* ---- print ------------------------------------------------------------- */

static int same_double(double a, double b)
{
  return a == b && signbit(a) == signbit(b);
}

static int print_double(FILE *f, double x)
{
  char buf[FPM_NUM_LEN];
  return fputs(fpm_num_text(x, buf, sizeof buf), f);
}

/* The YAML value y with y * scale == x bit for bit, and of those the one
 * with the shortest decimal form (120, not 119.99999999999999).  For an x
 * that came from a config, x / scale itself maps back to x (checked on 1e7
 * random angles), but a neighbour may print shorter, so a few ulps either
 * way are searched.  An x that no YAML value produces (set from C) gets
 * x / scale, the nearest there is. */
static double unscale(double x, double scale)
{
  double y0 = x / scale, up = y0, down = y0, best = y0;
  int i, best_digits = 99;
  if (scale == 1.0) return x;
  if (same_double(y0 * scale, x)) {
    best_digits = fpm_num_digits(y0);
  }
  for (i = 0; i < 8; i++) {
    up = nextafter(up, INFINITY);
    down = nextafter(down, -INFINITY);
    if (same_double(up * scale, x) && fpm_num_digits(up) < best_digits) {
      best = up;
      best_digits = fpm_num_digits(up);
    }
    if (same_double(down * scale, x) && fpm_num_digits(down) < best_digits) {
      best = down;
      best_digits = fpm_num_digits(down);
    }
  }
  return best;
}

static int print_label(FILE *f, const char *s)
{
  if (fputc('"', f) == EOF) return -1;
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    int r = (c == '"' || c == '\\') ? fprintf(f, "\\%c", c)
      : (c < 0x20 || c == 0x7f)     ? fprintf(f, "\\x%02X", c)
                                    : fputc(c, f);
    if (r < 0) return -1;
  }
  return fputc('"', f) == EOF ? -1 : 0;
}

int fpm_key_print(const fpm_key *k, const fpm_params *p, FILE *f)
{
  const char *base = (const char *)p;
  const double *d = (const double *)(base + k->offset);
  int c;
  switch (k->type) {
  case FPM_KT_NUMBER: return print_double(f, unscale(*d, k->scale));
  case FPM_KT_NUMBER3:
    if (fputc('[', f) == EOF || print_double(f, unscale(d[0], k->scale)) < 0 ||
        fputs(", ", f) == EOF || print_double(f, unscale(d[1], k->scale)) < 0 ||
        fputs(", ", f) == EOF || print_double(f, unscale(d[2], k->scale)) < 0)
      return -1;
    return fputc(']', f) == EOF ? -1 : 0;
  case FPM_KT_AUTO_NUMBER:
    if (*(const int *)(base + k->flag_offset)) return fputs(k->word ? k->word : "auto", f);
    return print_double(f, unscale(*d, k->scale));
  case FPM_KT_NUMBER_OR3:
    if (same_double(d[0], d[1]) && same_double(d[0], d[2]))
      return print_double(f, unscale(d[0], k->scale));
    if (fputc('[', f) == EOF || print_double(f, unscale(d[0], k->scale)) < 0 ||
        fputs(", ", f) == EOF || print_double(f, unscale(d[1], k->scale)) < 0 ||
        fputs(", ", f) == EOF || print_double(f, unscale(d[2], k->scale)) < 0)
      return -1;
    return fputc(']', f) == EOF ? -1 : 0;
  case FPM_KT_INT: return fprintf(f, "%d", *(const int *)(base + k->offset));
  case FPM_KT_LONG: return fprintf(f, "%ld", *(const long *)(base + k->offset));
  case FPM_KT_BOOL: return fputs(*(const int *)(base + k->offset) ? "true" : "false", f);
  case FPM_KT_ENUM: c = k->get_enum(p); return c < 0 ? -1 : fputs(k->choices[c], f);
  case FPM_KT_LABEL: return print_label(f, base + k->offset);
  }
  return -1;
}

int fpm_key_same(const fpm_key *k, const fpm_params *p, const fpm_params *q)
{
  char *a = NULL, *b = NULL;
  size_t na = 0, nb = 0;
  FILE *fa = open_memstream(&a, &na), *fb = open_memstream(&b, &nb);
  int same = 0;
  if (fa && fb && fpm_key_print(k, p, fa) >= 0 && fpm_key_print(k, q, fb) >= 0) {
    fflush(fa);
    fflush(fb);
    same = na == nb && memcmp(a, b, na) == 0;
  }
  if (fa) fclose(fa);
  if (fb) fclose(fb);
  free(a);
  free(b);
  return same;
}

/* The table is sized by its initializers, so a key added without bumping
 * FPM_NKEYS (or the reverse) stops the build here. */
_Static_assert(sizeof fpm_keys / sizeof fpm_keys[0] == FPM_NKEYS,
               "FPM_NKEYS must match the key table");
