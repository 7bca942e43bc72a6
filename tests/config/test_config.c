/* test_config.c — the config layer: the shipped configs, --set, the
 * write_yaml round trip, and one test per class of bad input (status,
 * file, line:column, key and what was expected).
 *
 * Usage: test_config CONFIG_DIR   (the project's configs/ folder)
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flexpm/config.h"
#include "materials.h" /* src/config, white-box */

/* The conversion the config layer promises: YAML degrees * (pi/180). */
static const double DEG = 3.14159265358979323846 / 180.0;

/* ---- helpers ----------------------------------------------------------- */

static const char *dir_of(void **state)
{
  return (const char *)*state;
}

static char *cat3(const char *a, const char *b, const char *c)
{
  size_t na = strlen(a), nb = strlen(b), nc = strlen(c);
  char *s = malloc(na + nb + nc + 1);
  assert_non_null(s);
  memcpy(s, a, na);
  memcpy(s + na, b, nb);
  memcpy(s + na + nb, c, nc + 1);
  return s;
}

static fpm_config *load_file(const char *dir, const char *name, const char *const *sets, int nsets)
{
  char *path = cat3(dir, "/", name);
  fpm_config *c = NULL;
  fpm_error e;
  fpm_status st = fpm_config_load(path, sets, nsets, &c, &e);
  if (st) fprintf(stderr, "unexpected error: %s\n", e.msg);
  free(path);
  assert_int_equal(st, FPM_OK);
  assert_non_null(c);
  return c;
}

static char *read_all(const char *path)
{
  FILE *f = fopen(path, "rb");
  char *s;
  long n;
  assert_non_null(f);
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  fseek(f, 0, SEEK_SET);
  s = malloc((size_t)n + 1);
  assert_non_null(s);
  assert_int_equal(fread(s, 1, (size_t)n, f), (size_t)n);
  s[n] = '\0';
  fclose(f);
  return s;
}

static void write_all(const char *path, const char *text)
{
  FILE *f = fopen(path, "wb");
  assert_non_null(f);
  fputs(text, f);
  assert_int_equal(fclose(f), 0);
}

/* Every field, bit for bit (doubles by memory, so -0 != 0 and NaN-safe). */
#define SAME(f) assert_memory_equal(&a->f, &b->f, sizeof a->f)
static void assert_params_equal(const fpm_params *a, const fpm_params *b)
{
  SAME(rail_angle);
  SAME(rail_offset);
  SAME(rail_stroke);
  SAME(link_length);
  SAME(platform_side);
  SAME(vertex_angle);
  SAME(slider_mass);
  SAME(platform_mass);
  SAME(platform_inertia);
  SAME(platform_inertia_auto);
  assert_string_equal(a->material, b->material);
  SAME(density);
  SAME(youngs_modulus);
  SAME(yield_strength);
  SAME(width);
  SAME(thickness);
  SAME(modes);
  SAME(kinetic_energy);
  SAME(gamma);
  SAME(formulation);
  SAME(baumgarte);
  SAME(kp);
  SAME(kd);
  SAME(pzt_enabled);
  SAME(kf);
  SAME(a1);
  SAME(a2);
  SAME(v_max);
  SAME(saturate);
  SAME(pzt_youngs_modulus);
  SAME(d31);
  SAME(pzt_width);
  SAME(pzt_thickness);
  SAME(home_x);
  SAME(home_y);
  SAME(home_phi);
  SAME(stroke);
  SAME(duration);
  SAME(direction);
  SAME(horizon);
  SAME(rtol);
  SAME(atol);
  SAME(output_dt);
  SAME(max_steps);
  SAME(settle_band);
  SAME(eta0);
  /* docs/servo.md §6 */
  SAME(ki);
  SAME(tau_f);
  SAME(force_max);
  SAME(force_unlimited);
  SAME(loop_delay);
  SAME(pade_order);
  SAME(tau_a);
  SAME(sample_rate);
  SAME(friction_coulomb);
  SAME(friction_viscous);
  SAME(friction_velocity);
  SAME(slider_disturbance);
  SAME(tau_v);
}
#undef SAME

/* Load TEXT (named t.yaml) and expect FPM_ERR_CONFIG with exactly WANT. */
static void expect_error_sets(const char *text, const char *const *sets, int nsets,
                              const char *want)
{
  fpm_config *c = (fpm_config *)1;
  fpm_error e;
  fpm_status st = fpm_config_load_string(text, "t.yaml", sets, nsets, &c, &e);
  const char *p;
  assert_int_equal(st, FPM_ERR_CONFIG);
  assert_int_equal(e.status, FPM_ERR_CONFIG);
  assert_null(c);
  for (p = e.msg; *p; p++)
    assert_true((unsigned char)*p >= 0x20);
  assert_string_equal(e.msg, want);
}

static void expect_error(const char *text, const char *want)
{
  expect_error_sets(text, NULL, 0, want);
}

/* A config that takes every key from paper.yaml (absolute path, since a
 * base in a string is relative to the current directory), then BODY,
 * which starts on line 2. */
static char *on_paper(const char *dir, const char *body)
{
  char *head = cat3("base: ", dir, "/paper.yaml\n");
  char *s = cat3(head, body, "");
  free(head);
  return s;
}

static void expect_body_error(void **state, const char *body, const char *want)
{
  char *text = on_paper(dir_of(state), body);
  expect_error(text, want);
  free(text);
}

static void expect_set_error(void **state, const char *set, const char *want)
{
  char *text = on_paper(dir_of(state), "");
  const char *sets[1];
  sets[0] = set;
  expect_error_sets(text, sets, 1, want);
  free(text);
}

/* Remove the line of TEXT that starts with PREFIX (which must exist). */
static void remove_line(char *text, const char *prefix)
{
  char *line = strstr(text, prefix), *end;
  assert_non_null(line);
  end = strchr(line, '\n');
  memmove(line, end + 1, strlen(end + 1) + 1);
}

/* paper.yaml with the line starting with PREFIX removed. */
static char *paper_without(const char *dir, const char *prefix)
{
  char *path = cat3(dir, "/paper.yaml", "");
  char *text = read_all(path);
  free(path);
  remove_line(text, prefix);
  return text;
}

/* Entry NAME of the built-in material library (which must have it). */
static fpm_material lib_material(const char *name)
{
  fpm_material *list, m;
  fpm_error e;
  int n, i;
  assert_int_equal(fpm_materials(&list, &n, &e), FPM_OK);
  for (i = 0; i < n && strcmp(list[i].name, name) != 0; i++)
    continue;
  assert_true(i < n);
  m = list[i];
  free(list);
  return m;
}

/* Expect the link's material values of P to be entry NAME's, bit for bit. */
static void assert_material(const fpm_params *p, const char *name)
{
  fpm_material m = lib_material(name);
  assert_memory_equal(&p->density, &m.density, sizeof m.density);
  assert_memory_equal(&p->youngs_modulus, &m.youngs_modulus, sizeof m.youngs_modulus);
  assert_memory_equal(&p->yield_strength, &m.yield_strength, sizeof m.yield_strength);
}

/* ---- the shipped configs ----------------------------------------------- */

static void paper_expected(fpm_params *p)
{
  memset(p, 0, sizeof *p);
  p->rail_angle[0] = 120 * DEG;
  p->rail_angle[1] = 270 * DEG;
  p->rail_angle[2] = 30 * DEG;
  p->rail_offset = 0.400;
  p->rail_stroke = 0.400;
  p->link_length = 0.200;
  p->platform_side = 0.100;
  p->vertex_angle[0] = -30 * DEG;
  p->vertex_angle[1] = 90 * DEG;
  p->vertex_angle[2] = 210 * DEG;
  p->slider_mass = 0.2;
  p->platform_mass = 0.2;
  p->platform_inertia = 0.0;
  p->platform_inertia_auto = 1;
  strcpy(p->material, "aluminium");
  p->density = 2770;
  p->youngs_modulus = 73e9;
  p->yield_strength = 276e6;
  p->width = 0.025;
  p->thickness = 0.0015;
  p->modes = 3;
  p->kinetic_energy = FPM_KE_PAPER;
  p->gamma = FPM_GAMMA_PAPER;
  p->formulation = FPM_FORM_EMBEDDED;
  p->baumgarte = 0;
  p->kp = 10000;
  p->kd = 500;
  p->pzt_enabled = 1;
  p->kf = 1500;
  p->a1 = 0.056;
  p->a2 = 0.106;
  p->v_max = 200;
  p->saturate = 1;
  p->pzt_youngs_modulus = 69e9;
  p->d31 = 179e-12;
  p->pzt_width = 0.025;
  p->pzt_thickness = 0.00075;
  p->home_x = 0;
  p->home_y = 0;
  p->home_phi = 10 * DEG;
  p->stroke = 0.002;
  p->duration = 0.010;
  p->direction = 0 * DEG;
  p->horizon = 0.100;
  p->rtol = 1e-8;
  p->atol = 1e-12;
  p->output_dt = 1e-4;
  p->max_steps = 100000;
  p->settle_band = 20e-6;
  /* docs/servo.md §6: the servo keys at their defaults (the ideal PD) */
  p->force_unlimited = 1;
  p->pade_order = 2;
  p->friction_velocity = 1e-3;
}

static void test_paper_defaults(void **state)
{
  fpm_config *c = load_file(dir_of(state), "paper.yaml", NULL, 0);
  const fpm_params *p = fpm_config_params(c);
  fpm_params want;
  paper_expected(&want);
  assert_params_equal(p, &want);
  assert_string_equal(fpm_config_name(c), "paper");
  assert_non_null(strstr(fpm_config_source_text(c), "/paper.yaml ----\n"));
  fpm_config_free(c);
}

/* paper.yaml and fpm_params_default() describe the same manipulator. */
static void test_paper_equals_c_defaults(void **state)
{
  fpm_config *c = load_file(dir_of(state), "paper.yaml", NULL, 0);
  fpm_params want;
  fpm_params_default(&want);
  assert_params_equal(fpm_config_params(c), &want);
  fpm_config_free(c);
}

static void test_case_configs(void **state)
{
  const char *dir = dir_of(state);
  fpm_params want;
  fpm_config *c;

  c = load_file(dir, "rigid.yaml", NULL, 0);
  paper_expected(&want);
  want.modes = 0;
  want.pzt_enabled = 0;
  assert_params_equal(fpm_config_params(c), &want);
  assert_string_equal(fpm_config_name(c), "rigid");
  fpm_config_free(c);

  c = load_file(dir, "aluminium.yaml", NULL, 0);
  paper_expected(&want);
  want.pzt_enabled = 0;
  assert_params_equal(fpm_config_params(c), &want);
  fpm_config_free(c);

  c = load_file(dir, "stiff730.yaml", NULL, 0);
  paper_expected(&want);
  want.youngs_modulus = 730e9;
  strcpy(want.material, "aluminium_730");
  want.pzt_enabled = 0;
  assert_params_equal(fpm_config_params(c), &want);
  fpm_config_free(c);

  c = load_file(dir, "aluminium_pzt.yaml", NULL, 0);
  paper_expected(&want);
  assert_params_equal(fpm_config_params(c), &want);
  assert_string_equal(fpm_config_name(c), "aluminium_pzt");
  fpm_config_free(c);
}

/* The source text: each base, then the file, each under a header line,
 * then one comment per --set. */
static void test_source_text(void **state)
{
  const char *dir = dir_of(state);
  const char *sets[] = {"control.kp=5", "pzt.enabled=true"};
  fpm_config *c = load_file(dir, "rigid.yaml", sets, 2);
  char *pp = cat3(dir, "/paper.yaml", ""), *rp = cat3(dir, "/rigid.yaml", "");
  char *paper = read_all(pp), *rigid = read_all(rp);
  char *h1 = cat3("# ---- ", pp, " ----\n"), *h2 = cat3("# ---- ", rp, " ----\n");
  char *want1 = cat3(h1, paper, h2);
  char *want = cat3(want1, rigid, "# --set control.kp=5\n# --set pzt.enabled=true\n");
  assert_string_equal(fpm_config_source_text(c), want);
  assert_int_equal(fpm_config_params(c)->kp, 5);
  free(pp);
  free(rp);
  free(paper);
  free(rigid);
  free(h1);
  free(h2);
  free(want1);
  free(want);
  fpm_config_free(c);
}

static void test_names(void **state)
{
  fpm_config *c;
  fpm_error e;
  char *text = on_paper(dir_of(state), "");
  assert_int_equal(fpm_config_load_string(text, "some/dir/case.yml", NULL, 0, &c, &e), FPM_OK);
  assert_string_equal(fpm_config_name(c), "case");
  fpm_config_free(c);
  assert_int_equal(fpm_config_load_string(text, "plain", NULL, 0, &c, &e), FPM_OK);
  assert_string_equal(fpm_config_name(c), "plain");
  assert_non_null(strstr(fpm_config_source_text(c), "# ---- plain ----\nbase: "));
  fpm_config_free(c);
  free(text);
}

/* ---- --set ------------------------------------------------------------- */

static void test_set_overrides(void **state)
{
  const char *sets[] = {
    "control.kp=2.5e4",                           /* number */
    "manipulator.rail_angles_deg=[100, 260, 20]", /* flow sequence */
    "model.formulation=multipliers",              /* enum */
    "model.kinetic_energy=\"full\"",              /* quoted enum */
    "pzt.saturate=false",                         /* bool */
    "link.material=steel",                        /* material (and its values) */
    "manipulator.platform_inertia=1.5e-4",        /* number instead of auto */
    "model.modes=6",                              /* integer */
    "control.kd=1",
    "control.kd=2", /* in order: last wins */
  };
  fpm_config *c = load_file(dir_of(state), "paper.yaml", sets, 10);
  const fpm_params *p = fpm_config_params(c);
  fpm_params want;
  paper_expected(&want);
  want.kp = 2.5e4;
  want.rail_angle[0] = 100 * DEG;
  want.rail_angle[1] = 260 * DEG;
  want.rail_angle[2] = 20 * DEG;
  want.formulation = FPM_FORM_MULTIPLIERS;
  want.kinetic_energy = FPM_KE_FULL;
  want.saturate = 0;
  strcpy(want.material, "steel");
  want.density = lib_material("steel").density;
  want.youngs_modulus = lib_material("steel").youngs_modulus;
  want.yield_strength = lib_material("steel").yield_strength;
  want.platform_inertia = 1.5e-4;
  want.platform_inertia_auto = 0;
  want.modes = 6;
  want.kd = 2;
  assert_params_equal(p, &want);
  fpm_config_free(c);
}

static void test_set_block_sequence(void **state)
{
  const char *sets[] = {"manipulator.platform_vertex_angles_deg=\n- 1\n- 2\n- 3\n"};
  fpm_config *c = load_file(dir_of(state), "paper.yaml", sets, 1);
  assert_memory_equal(&fpm_config_params(c)->vertex_angle[2], &(double){3 * DEG}, sizeof(double));
  fpm_config_free(c);
}

static void test_set_validated(void **state)
{
  expect_set_error(state, "control.kp=abc",
                   "--set 'control.kp=abc': control.kp: expected a number >= 0 [N/m], got 'abc'");
  expect_set_error(state, "model.modes=9",
                   "--set 'model.modes=9': model.modes: expected an integer from 0 to 8, got '9'");
  expect_set_error(state, "pzt.enabled=yes",
                   "--set 'pzt.enabled=yes': pzt.enabled: expected true or false, got 'yes'");
  expect_set_error(
    state, "model.gamma=Exact",
    "--set 'model.gamma=Exact': model.gamma: expected one of: paper, exact, got 'Exact'");
  expect_set_error(state, "manipulator.rail_angles_deg=[1, 2]",
                   "--set 'manipulator.rail_angles_deg=[1, 2]': manipulator.rail_angles_deg: "
                   "expected a sequence of 3 finite numbers [deg], got a sequence of 2 items");
  expect_set_error(state, "control.kp=[1,",
                   "--set 'control.kp=[1,': YAML syntax error: did not find expected node "
                   "content (while parsing a flow node)");
  expect_set_error(state, "control.kp=",
                   "--set 'control.kp=': control.kp: expected a number >= 0 [N/m], "
                   "got an empty value");
  /* A --set breaks a relation: the message points at the --set. */
  expect_set_error(state, "pzt.a1=0.2",
                   "--set 'pzt.a1=0.2': pzt.a1 (0.2) must be less than pzt.a2 (0.106)");
}

static void test_set_bad_syntax(void **state)
{
  expect_set_error(state, "control.kp", "--set 'control.kp': expected section.key=value");
  expect_set_error(state, "kp=5", "--set 'kp=5': expected section.key=value");
  expect_set_error(state, "base=x.yaml", "--set 'base=x.yaml': expected section.key=value");
}

static void test_set_unknown_key(void **state)
{
  expect_set_error(state, "control.kz=1",
                   "--set 'control.kz=1': control.kz: unknown key (the keys of control are: "
                   "kp, kd, ki, derivative_filter_tau, force_max, loop_delay, delay_pade_order, "
                   "actuator_tau, sample_rate)");
  expect_set_error(state, "contrl.kp=1",
                   "--set 'contrl.kp=1': unknown section 'contrl' (known: manipulator, link, "
                   "model, control, pzt, trajectory, simulation, metrics)");
}

/* ---- write_yaml round trip --------------------------------------------- */

/* Write P, load the output again, and expect the identical params. */
static char *round_trip(const fpm_params *p)
{
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  fpm_config *c;
  fpm_error e;
  fpm_status st;
  assert_non_null(f);
  assert_int_equal(fpm_config_write_yaml(p, f), 0);
  assert_int_equal(fclose(f), 0);
  st = fpm_config_load_string(buf, "written.yaml", NULL, 0, &c, &e);
  if (st) fprintf(stderr, "%s\n%s\n", e.msg, buf);
  assert_int_equal(st, FPM_OK);
  assert_params_equal(fpm_config_params(c), p);
  fpm_config_free(c);
  return buf;
}

static void test_round_trip_paper(void **state)
{
  fpm_config *c = load_file(dir_of(state), "paper.yaml", NULL, 0);
  char *text = round_trip(fpm_config_params(c));
  /* Degrees come back as the numbers that were written, not 119.99999... */
  assert_non_null(strstr(text, "  rail_angles_deg: [120, 270, 30]"));
  assert_non_null(strstr(text, "  platform_vertex_angles_deg: [-30, 90, 210]"));
  assert_non_null(strstr(text, "  home_phi_deg: 10 "));
  assert_non_null(strstr(text, "  platform_inertia: auto "));
  free(text);
  fpm_config_free(c);
}

static void test_round_trip_odd(void **state)
{
  const char *sets[] = {
    "manipulator.rail_angles_deg=[0.1, -359.99999999999994, 1e-300]",
    "manipulator.platform_vertex_angles_deg=[33.333333333333336, 1e300, -0]",
    "trajectory.home_phi_deg=-12.345678901234567",
    "trajectory.direction_deg=1e-310",
    "trajectory.home_x=-0",
    "trajectory.home_y=0.30000000000000004",
    "link.material=\"beryllium\"",
    "link.youngs_modulus=3.0300000000000006e11",
    "link.yield_strength=1e-300",
    "manipulator.platform_inertia=1.2345678901234567e-5",
    "model.kinetic_energy=full",
    "model.gamma=exact",
    "model.formulation=multipliers",
    "model.modes=8",
    "model.baumgarte=12.5",
    "pzt.saturate=false",
    "pzt.enabled=false",
    "simulation.max_steps=2147483647",
    "control.kp=4.9406564584124654e-324",
    "control.kd=1.7976931348623157e308",
    "simulation.rtol=0.1",
  };
  fpm_config *c = load_file(dir_of(state), "paper.yaml", sets, (int)(sizeof sets / sizeof sets[0]));
  const fpm_params *p = fpm_config_params(c);
  assert_string_equal(p->material, "beryllium");
  assert_true(p->home_x == 0 && 1 / p->home_x < 0); /* -0 kept */
  free(round_trip(p));
  fpm_config_free(c);
}

/* The servo keys (docs/servo.md §6): every one set away from its default
 * reads back bit for bit; at their defaults they are not written, so that
 * the resolved config of the paper's cases is what it was before them. */
static void test_servo_keys_round_trip(void **state)
{
  const char *sets[] = {
    "control.ki=2.5e5",
    "control.derivative_filter_tau=3e-5",
    "control.force_max=120",
    "control.loop_delay=1.5e-4",
    "control.delay_pade_order=3",
    "control.actuator_tau=1e-4",
    "control.sample_rate=10000",
    "manipulator.rail_friction_coulomb=2",
    "manipulator.rail_friction_viscous=3.5",
    "manipulator.rail_friction_velocity=1e-2",
    "manipulator.slider_disturbance=[1, -0.5, 0]",
    "pzt.amplifier_tau=2e-5",
  };
  fpm_config *c = load_file(dir_of(state), "paper.yaml", sets, (int)(sizeof sets / sizeof sets[0]));
  const fpm_params *p = fpm_config_params(c);
  char *text;
  assert_true(p->ki == 2.5e5 && p->tau_f == 3e-5 && p->force_max == 120 && !p->force_unlimited &&
              p->loop_delay == 1.5e-4 && p->pade_order == 3 && p->tau_a == 1e-4 &&
              p->sample_rate == 10000 && p->friction_coulomb == 2 && p->friction_viscous == 3.5 &&
              p->friction_velocity == 1e-2 && p->slider_disturbance[0] == 1 &&
              p->slider_disturbance[1] == -0.5 && p->slider_disturbance[2] == 0 &&
              p->tau_v == 2e-5);
  text = round_trip(p);
  assert_non_null(strstr(text, "  slider_disturbance: [1, -0.5, 0] "));
  assert_non_null(strstr(text, "  force_max: 120 "));
  free(text);
  fpm_config_free(c);
  /* one number is the force on every slider */
  sets[0] = "manipulator.slider_disturbance=0.75";
  c = load_file(dir_of(state), "paper.yaml", sets, 1);
  p = fpm_config_params(c);
  assert_true(p->slider_disturbance[0] == 0.75 && p->slider_disturbance[1] == 0.75 &&
              p->slider_disturbance[2] == 0.75);
  text = round_trip(p);
  assert_non_null(strstr(text, "  slider_disturbance: 0.75 "));
  free(text);
  fpm_config_free(c);
  c = load_file(dir_of(state), "paper.yaml", NULL, 0);
  text = round_trip(fpm_config_params(c));
  assert_null(strstr(text, "loop_delay"));
  assert_null(strstr(text, "force_max"));
  assert_null(strstr(text, "slider_disturbance"));
  assert_null(strstr(text, "amplifier_tau"));
  free(text);
  fpm_config_free(c);
}

/* Each servo key is checked like every other: file, line, column, key,
 * value and what was expected. */
static void test_servo_key_errors(void **state)
{
  expect_body_error(state, "control:\n  actuator_tau: -1e-4\n",
                    "t.yaml:3:17: control.actuator_tau: expected a number >= 0 [s], got '-1e-4'");
  expect_body_error(state, "control:\n  delay_pade_order: 4\n",
                    "t.yaml:3:21: control.delay_pade_order: expected an integer from 1 to 3, "
                    "got '4'");
  expect_body_error(state, "control:\n  force_max: 0\n",
                    "t.yaml:3:14: control.force_max: expected a number > 0 [N] or none, "
                    "got '0'");
  expect_body_error(state, "control:\n  sample_rate: 500\n",
                    "t.yaml:3:16: control.sample_rate: expected 0 (continuous) or a number "
                    ">= 10/trajectory.duration = 1000 [Hz], got 500 (trajectory.duration "
                    "0.010)");
  expect_body_error(state, "pzt:\n  amplifier_tau: -2e-5\n",
                    "t.yaml:3:18: pzt.amplifier_tau: expected a number >= 0 [s], got '-2e-5'");
  expect_body_error(state, "manipulator:\n  slider_disturbance: [1, 2]\n",
                    "t.yaml:3:23: manipulator.slider_disturbance: expected a finite number [N] "
                    "or a sequence of 3, got a sequence of 2 items");
  expect_body_error(state, "manipulator:\n  rail_friction_velocity: 0\n",
                    "t.yaml:3:27: manipulator.rail_friction_velocity: expected a number > 0 "
                    "[m/s], got '0'");
}

/* A material label set from C is printed escaped; a name the library does
 * not have is refused when read back, quoting the escaped value. */
static void test_write_odd_label(void **state)
{
  fpm_config *c = load_file(dir_of(state), "paper.yaml", NULL, 0);
  fpm_params p = *fpm_config_params(c);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  fpm_error e;
  fpm_config *back = (fpm_config *)1;
  assert_non_null(f);
  strcpy(p.material, "al \"7075\" \\ \xc3\xa9");
  assert_int_equal(fpm_config_write_yaml(&p, f), 0);
  assert_int_equal(fclose(f), 0);
  assert_non_null(strstr(buf, "\n  material: \"al \\\"7075\\\" \\\\ \xc3\xa9\"  # "));
  assert_int_equal(fpm_config_load_string(buf, "w.yaml", NULL, 0, &back, &e), FPM_ERR_CONFIG);
  assert_null(back);
  assert_non_null(strstr(e.msg,
                         ": link.material: expected one of the materials in "
                         "configs/materials.yaml ("));
  assert_non_null(strstr(e.msg,
                         ") or custom, got '\"al \"7075\" \\ \xc3\xa9\"' "
                         "(a quoted string)"));
  free(buf);
  fpm_config_free(c);
}

/* Degrees -> radians -> written degrees -> radians must be bit exact for
 * any degree value a user can write. */
static void test_round_trip_degrees(void **state)
{
  uint64_t x = 0x9E3779B97F4A7C15u;
  int i;
  for (i = 0; i < 150; i++) {
    char s[5][160];
    const char *sets[5];
    double v[8];
    fpm_config *c;
    int j;
    for (j = 0; j < 8; j++) {
      x = x * 6364136223846793005u + 1442695040888963407u;
      /* uniform in [-720, 720), then every few a short decimal */
      v[j] = ((double)(x >> 11) / 9007199254740992.0 - 0.5) * 1440.0;
      if (j % 3 == 0) v[j] = (double)(long)(v[j] * 1000) / 1000;
    }
    snprintf(s[0], sizeof s[0], "manipulator.rail_angles_deg=[%.17g, %.17g, %.17g]", v[0], v[1],
             v[2]);
    snprintf(s[1], sizeof s[1], "manipulator.platform_vertex_angles_deg=[%.17g, %.17g, %.17g]",
             v[3], v[4], v[5]);
    snprintf(s[2], sizeof s[2], "trajectory.home_phi_deg=%.17g", v[6]);
    snprintf(s[3], sizeof s[3], "trajectory.direction_deg=%.17g", v[7]);
    snprintf(s[4], sizeof s[4], "trajectory.home_x=%.17g", v[0] * 1e-3);
    for (j = 0; j < 5; j++)
      sets[j] = s[j];
    c = load_file(dir_of(state), "paper.yaml", sets, 5);
    free(round_trip(fpm_config_params(c)));
    fpm_config_free(c);
  }
}

/* ---- one test per class of bad input ----------------------------------- */

static void test_err_unknown_key(void **state)
{
  expect_body_error(state, "control:\n  kp: 1\n  kz: 3\n",
                    "t.yaml:4:3: control.kz: unknown key (the keys of control are: "
                    "kp, kd, ki, derivative_filter_tau, force_max, loop_delay, delay_pade_order, "
                    "actuator_tau, sample_rate)");
}

static void test_err_unknown_section(void **state)
{
  expect_body_error(state, "controller:\n  kp: 1\n",
                    "t.yaml:2:1: unknown section 'controller' (known: base, manipulator, "
                    "link, model, control, pzt, trajectory, simulation, metrics)");
}

static void test_err_duplicate_key(void **state)
{
  expect_body_error(state, "control:\n  kp: 1\n  kd: 2\n  kp: 3\n",
                    "t.yaml:5:3: control.kp: duplicate key (first at line 3, column 3)");
  expect_body_error(state, "control:\n  kp: 1\ncontrol:\n  kd: 3\n",
                    "t.yaml:4:1: control: duplicate section (first at line 2, column 1)");
}

static void test_err_wrong_type(void **state)
{
  expect_body_error(state, "control:\n  kp: fast\n",
                    "t.yaml:3:7: control.kp: expected a number >= 0 [N/m], got 'fast'");
  expect_body_error(state, "control:\n  kp: {a: 1}\n",
                    "t.yaml:3:7: control.kp: expected a number >= 0 [N/m], got a mapping");
  expect_body_error(
    state, "control: 3\n",
    "t.yaml:2:10: control: expected a mapping of keys (kp, kd, ki, derivative_filter_tau, "
    "force_max, loop_delay, delay_pade_order, actuator_tau, sample_rate), got '3'");
  expect_body_error(state, "link:\n  material: [a]\n",
                    "t.yaml:3:13: link.material: expected a label of 1 to 63 bytes "
                    "without control characters, got a sequence of 1 item");
}

static void test_err_lax_numbers(void **state)
{
  static const char *const bad[] = {
    "12abc", "010",   "1.5x", "nan", ".inf", "-.inf", ".NaN", "inf",  "1e999", "-1e999",
    "0x10",  "1_000", "1e",   "+",   ".",    "1.2.3", "1e5x", "00.5", "",
  };
  size_t i;
  for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char body[96], want[192];
    snprintf(body, sizeof body, "control:\n  kp: %s\n", bad[i]);
    if (bad[i][0])
      snprintf(want, sizeof want, "t.yaml:3:7: control.kp: expected a number >= 0 [N/m], got '%s'",
               bad[i]);
    else
      snprintf(want, sizeof want,
               "t.yaml:3:6: control.kp: expected a number >= 0 [N/m], got an empty value");
    expect_body_error(state, body, want);
  }
  expect_body_error(state, "control:\n  kp: \"12\"\n",
                    "t.yaml:3:7: control.kp: expected a number >= 0 [N/m], "
                    "got '\"12\"' (a quoted string)");
  expect_body_error(state, "control:\n  kp: '12'\n",
                    "t.yaml:3:7: control.kp: expected a number >= 0 [N/m], "
                    "got '\"12\"' (a quoted string)");
}

static void test_err_integer_expected(void **state)
{
  expect_body_error(state, "model:\n  modes: 3.0\n",
                    "t.yaml:3:10: model.modes: expected an integer from 0 to 8, got '3.0'");
  expect_body_error(state, "model:\n  modes: 1e0\n",
                    "t.yaml:3:10: model.modes: expected an integer from 0 to 8, got '1e0'");
  expect_body_error(state, "simulation:\n  max_steps: 99999999999999999999\n",
                    "t.yaml:3:14: simulation.max_steps: expected an integer > 0, "
                    "got '99999999999999999999'");
}

static void test_err_modes_range(void **state)
{
  expect_body_error(state, "model:\n  modes: 9\n",
                    "t.yaml:3:10: model.modes: expected an integer from 0 to 8, got '9'");
  expect_body_error(state, "model:\n  modes: -1\n",
                    "t.yaml:3:10: model.modes: expected an integer from 0 to 8, got '-1'");
}

static void test_err_negative_length(void **state)
{
  expect_body_error(state, "manipulator:\n  link_length: -0.2\n",
                    "t.yaml:3:16: manipulator.link_length: expected a number > 0 [m], got '-0.2'");
}

static void test_err_zero_mass(void **state)
{
  expect_body_error(state, "manipulator:\n  platform_mass: 0\n",
                    "t.yaml:3:18: manipulator.platform_mass: expected a number > 0 [kg], got '0'");
}

static void test_err_other_bounds(void **state)
{
  expect_body_error(
    state, "simulation:\n  rtol: 0.2\n",
    "t.yaml:3:9: simulation.rtol: expected a number >= 1e-15 and <= 0.1, got '0.2'");
  /* Subnormal and absurd tolerances and times are refused with their range. */
  expect_body_error(
    state, "simulation:\n  atol: 1e-320\n",
    "t.yaml:3:9: simulation.atol: expected a number >= 1e-30 and <= 1, got '1e-320'");
  expect_body_error(state, "trajectory:\n  duration: 1e-320\n",
                    "t.yaml:3:13: trajectory.duration: expected a number >= 1e-06 and <= 1000 [s], "
                    "got '1e-320'");
  expect_body_error(state, "simulation:\n  horizon: 1e5\n",
                    "t.yaml:3:12: simulation.horizon: expected a number >= 1e-06 and <= 10000 [s], "
                    "got '1e5'");
  expect_body_error(state, "manipulator:\n  platform_inertia: 0\n",
                    "t.yaml:3:21: manipulator.platform_inertia: expected a number > 0 "
                    "[kg m^2] or auto, got '0'");
}

static void test_err_a1_a2(void **state)
{
  expect_body_error(state, "pzt:\n  a1: 0.2\n  a2: 0.1\n",
                    "t.yaml:4:7: pzt.a1 (0.2) must be less than pzt.a2 (0.1)");
  expect_body_error(state, "pzt:\n  a1: 0.106\n",
                    "t.yaml:3:7: pzt.a1 (0.106) must be less than pzt.a2 (0.106)");
}

static void test_err_patch_outside(void **state)
{
  expect_body_error(state, "manipulator:\n  link_length: 0.1\n",
                    "t.yaml:3:16: pzt.a2 (0.106) must not exceed manipulator.link_length "
                    "(0.1): patch outside the link");
}

static void test_err_other_relations(void **state)
{
  expect_body_error(state, "pzt:\n  width: 0.03\n",
                    "t.yaml:3:10: pzt.width (0.03) must not exceed link.width (0.025): "
                    "patch wider than the link");
  expect_body_error(state, "simulation:\n  output_dt: 0.5\n",
                    "t.yaml:3:14: simulation.output_dt (0.5) must not exceed "
                    "simulation.horizon (0.100)");
  expect_body_error(state, "simulation:\n  horizon: 0.005\n",
                    "t.yaml:3:12: trajectory.duration (0.010) must not exceed "
                    "simulation.horizon (0.005)");
}

static void test_err_bad_enum(void **state)
{
  expect_body_error(state, "model:\n  formulation: lagrange\n",
                    "t.yaml:3:16: model.formulation: expected one of: embedded, "
                    "multipliers, got 'lagrange'");
  expect_body_error(state, "model:\n  kinetic_energy: Paper\n",
                    "t.yaml:3:19: model.kinetic_energy: expected one of: paper, full, "
                    "got 'Paper'");
}

static void test_err_bad_bool(void **state)
{
  expect_body_error(state, "pzt:\n  enabled: yes\n",
                    "t.yaml:3:12: pzt.enabled: expected true or false, got 'yes'");
  expect_body_error(state, "pzt:\n  saturate: True\n",
                    "t.yaml:3:13: pzt.saturate: expected true or false, got 'True'");
  expect_body_error(state, "pzt:\n  enabled: \"true\"\n",
                    "t.yaml:3:12: pzt.enabled: expected true or false, got '\"true\"' "
                    "(a quoted string)");
}

static void test_err_sequence_length(void **state)
{
  expect_body_error(state, "manipulator:\n  rail_angles_deg: [120, 270]\n",
                    "t.yaml:3:20: manipulator.rail_angles_deg: expected a sequence of 3 "
                    "finite numbers [deg], got a sequence of 2 items");
  expect_body_error(state, "manipulator:\n  rail_angles_deg:\n    - 1\n    - 2\n    - 3\n    - 4\n",
                    "t.yaml:4:5: manipulator.rail_angles_deg: expected a sequence of 3 "
                    "finite numbers [deg], got a sequence of 4 items");
  expect_body_error(state, "manipulator:\n  rail_angles_deg: 120\n",
                    "t.yaml:3:20: manipulator.rail_angles_deg: expected a sequence of 3 "
                    "finite numbers [deg], got '120'");
  expect_body_error(state, "manipulator:\n  rail_angles_deg: [120, 27O, 30]\n",
                    "t.yaml:3:26: manipulator.rail_angles_deg (item 2): expected a "
                    "finite number [deg], got '27O'");
}

static void test_err_missing_required(void **state)
{
  char *text = paper_without(dir_of(state), "  kf:");
  expect_error(text, "t.yaml: pzt.kf: missing required value (a number >= 0 [V s/m])");
  free(text);
  text = paper_without(dir_of(state), "  rail_angles_deg:");
  expect_error(text,
               "t.yaml: manipulator.rail_angles_deg: missing required value "
               "(a sequence of 3 finite numbers [deg])");
  free(text);
  /* Optional keys may be left out; they take their defaults. */
  {
    fpm_config *c;
    fpm_error e;
    text = paper_without(dir_of(state), "  platform_inertia:");
    remove_line(text, "  max_steps:");
    remove_line(text, "  material:");
    assert_int_equal(fpm_config_load_string(text, "t.yaml", NULL, 0, &c, &e), FPM_OK);
    assert_int_equal(fpm_config_params(c)->platform_inertia_auto, 1);
    assert_int_equal(fpm_config_params(c)->max_steps, 100000);
    assert_string_equal(fpm_config_params(c)->material, "custom");
    fpm_config_free(c);
    free(text);
  }
}

static void test_err_yaml_syntax(void **state)
{
  (void)state;
  expect_error("model:\n  modes: 3\n   gamma: paper\n",
               "t.yaml:3:9: YAML syntax error: mapping values are not allowed in this context");
  expect_error("control: {kp: 1, kd: 2\n",
               "t.yaml:2:1: YAML syntax error: did not find expected ',' or '}' "
               "(while parsing a flow mapping at line 1, column 10)");
  expect_error("model:\n\tmodes: 3\n",
               "t.yaml:2:1: YAML syntax error: found character that cannot start any "
               "token (while scanning for the next token at line 2, column 1) "
               "(a tab: YAML indents with spaces only)");
  expect_error("model:\n  modes: \xff\n",
               "t.yaml:2:10: YAML syntax error: invalid leading UTF-8 octet");
  expect_error("model: {}\n---\nmodel: {}\n",
               "t.yaml:2:1: a second YAML document starts here (one is allowed)");
}

static void test_err_unsupported_yaml(void **state)
{
  (void)state;
  expect_error("control:\n  kp: &a 1\n  kd: *a\n", "t.yaml:3:7: YAML aliases are not supported");
  expect_error("control:\n  kp: !!float 1\n", "t.yaml:2:7: YAML tags are not supported");
  expect_error("- 1\n",
               "t.yaml:1:1: expected a mapping of sections (base, manipulator, "
               "link, model, control, pzt, trajectory, simulation, metrics), "
               "got a sequence of 1 item");
  expect_error("? [a]\n: 1\n", "t.yaml:1:3: expected a key name, got a sequence of 1 item");
}

static void test_err_missing_file(void **state)
{
  fpm_config *c = (fpm_config *)1;
  fpm_error e;
  char *text;
  assert_int_equal(fpm_config_load("/nonexistent/dir/x.yaml", NULL, 0, &c, &e), FPM_ERR_CONFIG);
  assert_null(c);
  assert_string_equal(e.msg, "/nonexistent/dir/x.yaml: cannot read: No such file or directory");
  assert_int_equal(fpm_config_load(dir_of(state), NULL, 0, &c, &e), FPM_ERR_CONFIG);
  assert_non_null(strstr(e.msg, ": cannot read: Is a directory"));
  text = on_paper("/nonexistent", "");
  expect_error(text,
               "t.yaml:1:7: base: cannot read '/nonexistent/paper.yaml': "
               "No such file or directory");
  free(text);
}

/* Files in a fresh temporary directory, removed at the end. */
typedef struct {
  char dir[64];
  char *names[16];
  int n;
} tmpfiles;

static char *tmp_add(tmpfiles *t, const char *name, const char *text)
{
  char *path = cat3(t->dir, "/", name);
  write_all(path, text);
  t->names[t->n++] = path;
  return path;
}

static void tmp_init(tmpfiles *t)
{
  strcpy(t->dir, "/tmp/fpm_test_config_XXXXXX");
  assert_non_null(mkdtemp(t->dir));
  t->n = 0;
}

static void tmp_remove(tmpfiles *t)
{
  int i;
  for (i = 0; i < t->n; i++) {
    unlink(t->names[i]);
    free(t->names[i]);
  }
  rmdir(t->dir);
}

/* Load PATH, remove the files, then expect the error (WANT after the
 * directory prefix). */
static void expect_file_error(tmpfiles *t, const char *path, const char *want)
{
  fpm_config *c = (fpm_config *)1;
  fpm_error e;
  fpm_status st = fpm_config_load(path, NULL, 0, &c, &e);
  char *full = cat3(t->dir, "/", want);
  char *p;
  /* The message may name the directory several times: expand each "@/". */
  while ((p = strstr(full, "@/"))) {
    char *head, *next;
    *p = '\0';
    head = cat3(full, t->dir, "/");
    next = cat3(head, p + 2, "");
    free(head);
    free(full);
    full = next;
  }
  tmp_remove(t);
  assert_int_equal(st, FPM_ERR_CONFIG);
  assert_null(c);
  assert_string_equal(e.msg, full);
  free(full);
}

static void test_err_base_cycle(void **state)
{
  tmpfiles t;
  char *a;
  (void)state;
  tmp_init(&t);
  a = tmp_add(&t, "a.yaml", "base: b.yaml\n");
  tmp_add(&t, "b.yaml", "# b\nbase: ./a.yaml\n");
  expect_file_error(&t, a, "b.yaml:2:7: base: cycle of bases: @/a.yaml -> @/b.yaml -> @/./a.yaml");

  tmp_init(&t);
  a = tmp_add(&t, "self.yaml", "base: self.yaml\n");
  expect_file_error(&t, a, "self.yaml:1:7: base: cycle of bases: @/self.yaml -> @/self.yaml");
}

static void test_err_base_depth(void **state)
{
  tmpfiles t;
  char name[16], text[64], *paper = cat3("base: ", dir_of(state), "/paper.yaml\n");
  char *c1 = NULL, *c2 = NULL;
  fpm_config *c;
  fpm_error e;
  int i;
  tmp_init(&t);
  for (i = 1; i <= 9; i++) {
    char *p;
    snprintf(name, sizeof name, "c%d.yaml", i);
    snprintf(text, sizeof text, "base: c%d.yaml\n", i + 1);
    p = tmp_add(&t, name, i < 9 ? text : paper);
    if (i == 1) c1 = p;
    if (i == 2) c2 = p;
  }
  free(paper);
  /* c2 -> ... -> c9 -> paper: 8 levels of base, allowed. */
  assert_int_equal(fpm_config_load(c2, NULL, 0, &c, &e), FPM_OK);
  assert_string_equal(fpm_config_name(c), "c2");
  fpm_config_free(c);
  /* c1 adds a ninth. */
  expect_file_error(&t, c1, "c9.yaml:1:7: base: more than 8 levels of base files");
}

static void test_err_in_base_file(void **state)
{
  tmpfiles t;
  char *bad = paper_without(dir_of(state), "  kd:"), *child, *p;
  p = strstr(bad, "  kp: 10000");
  memcpy(p, "  kp: 1e+x ", 11);
  tmp_init(&t);
  tmp_add(&t, "bad.yaml", bad);
  child = tmp_add(&t, "child.yaml", "base: bad.yaml\n");
  free(bad);
  expect_file_error(&t, child,
                    "bad.yaml:34:7: control.kp: expected a number >= 0 [N/m], got '1e+x'");
}

static void test_err_messages_are_clean(void **state)
{
  char body[200];
  /* Control characters are escaped, long values cut. */
  expect_body_error(state, "control:\n  kp: \"a\\x01\\tb\"\n",
                    "t.yaml:3:7: control.kp: expected a number >= 0 [N/m], "
                    "got '\"a\\x01\\x09b\"' (a quoted string)");
  snprintf(body, sizeof body, "link:\n  material: %s\n",
           "x123456789x123456789x123456789x123456789x123456789x123456789x123");
  expect_body_error(state, body,
                    "t.yaml:3:13: link.material: expected a label of 1 to 63 bytes "
                    "without control characters, got "
                    "'x123456789x123456789x123456789x123456789x123456789x123456789...'");
  expect_body_error(state, "link:\n  material: \"a\\nb\"\n",
                    "t.yaml:3:13: link.material: expected a label of 1 to 63 bytes "
                    "without control characters, got '\"a\\x0Ab\"' (a quoted string)");
}

/* ---- the material library ---------------------------------------------- */

/* The params of paper.yaml with BODY (from line 2) and SETS. */
static fpm_params paper_with(void **state, const char *body, const char *const *sets, int nsets)
{
  char *text = on_paper(dir_of(state), body);
  fpm_config *c = NULL;
  fpm_error e;
  fpm_params p;
  fpm_status st = fpm_config_load_string(text, "t.yaml", sets, nsets, &c, &e);
  if (st) fprintf(stderr, "unexpected error: %s\n", e.msg);
  assert_int_equal(st, FPM_OK);
  p = *fpm_config_params(c);
  fpm_config_free(c);
  free(text);
  return p;
}

/* paper_expected() with the material NAME's values. */
static void paper_in(fpm_params *want, const char *name)
{
  fpm_material m = lib_material(name);
  paper_expected(want);
  strcpy(want->material, name);
  want->density = m.density;
  want->youngs_modulus = m.youngs_modulus;
  want->yield_strength = m.yield_strength;
}

static void test_material_supplies_values(void **state)
{
  fpm_params p = paper_with(state, "link:\n  material: steel\n", NULL, 0), want;
  paper_in(&want, "steel");
  assert_params_equal(&p, &want);
  /* A quoted name is the same name (fpm_config_write_yaml quotes labels). */
  p = paper_with(state, "link:\n  material: \"titanium\"\n", NULL, 0);
  paper_in(&want, "titanium");
  assert_params_equal(&p, &want);
  /* custom takes nothing: the values stay those of the base. */
  p = paper_with(state, "link:\n  material: custom\n", NULL, 0);
  paper_expected(&want);
  strcpy(want.material, "custom");
  assert_params_equal(&p, &want);
}

/* The explicit keys of a file override its material, wherever written. */
static void test_material_explicit_override(void **state)
{
  fpm_params p, want;
  paper_in(&want, "steel");
  want.youngs_modulus = 190e9;
  p = paper_with(state, "link:\n  material: steel\n  youngs_modulus: 190e9\n", NULL, 0);
  assert_params_equal(&p, &want);
  p = paper_with(state, "link:\n  youngs_modulus: 190e9\n  material: steel\n", NULL, 0);
  assert_params_equal(&p, &want);
  paper_in(&want, "cfrp_ud");
  want.density = 1600;
  want.yield_strength = 1e9;
  p = paper_with(state, "link:\n  yield_strength: 1e9\n  material: cfrp_ud\n  density: 1600\n",
                 NULL, 0);
  assert_params_equal(&p, &want);
}

/* A file's material beats the explicit keys of its base; keys the file
 * does not set keep the base's values, material or explicit. */
static void test_material_base_and_child(void **state)
{
  tmpfiles t;
  char *head = cat3("base: ", dir_of(state), "/paper.yaml\n");
  char *base =
    cat3(head, "link:\n  material: titanium\n  density: 1234\n  youngs_modulus: 99e9\n", "");
  fpm_params want;
  fpm_config *c;
  tmp_init(&t);
  tmp_add(&t, "base.yaml", base);
  tmp_add(&t, "steel.yaml", "base: base.yaml\nlink:\n  material: steel\n");
  tmp_add(&t, "yield.yaml", "base: base.yaml\nlink:\n  yield_strength: 5e8\n");
  tmp_add(&t, "custom.yaml", "base: base.yaml\nlink:\n  material: custom\n");

  c = load_file(t.dir, "steel.yaml", NULL, 0);
  paper_in(&want, "steel");
  assert_params_equal(fpm_config_params(c), &want);
  fpm_config_free(c);

  c = load_file(t.dir, "yield.yaml", NULL, 0);
  paper_in(&want, "titanium");
  want.density = 1234;
  want.youngs_modulus = 99e9;
  want.yield_strength = 5e8;
  assert_params_equal(fpm_config_params(c), &want);
  fpm_config_free(c);

  c = load_file(t.dir, "custom.yaml", NULL, 0);
  paper_in(&want, "titanium");
  strcpy(want.material, "custom");
  want.density = 1234;
  want.youngs_modulus = 99e9;
  assert_params_equal(fpm_config_params(c), &want);
  fpm_config_free(c);

  tmp_remove(&t);
  free(head);
  free(base);
}

/* Each --set is a layer after the files, in order. */
static void test_material_set(void **state)
{
  const char *body = "link:\n  material: steel\n  density: 8000\n  youngs_modulus: 190e9\n";
  const char *ti[] = {"link.material=titanium"};
  const char *ti_then_density[] = {"link.material=titanium", "link.density=5000"};
  const char *density_then_ti[] = {"link.density=5000", "link.material=titanium"};
  const char *custom[] = {"link.material=custom"};
  fpm_params p, want;
  p = paper_with(state, body, ti, 1);
  paper_in(&want, "titanium");
  assert_params_equal(&p, &want);
  p = paper_with(state, body, density_then_ti, 2);
  assert_params_equal(&p, &want);
  p = paper_with(state, body, ti_then_density, 2);
  want.density = 5000;
  assert_params_equal(&p, &want);
  p = paper_with(state, body, custom, 1);
  paper_in(&want, "steel");
  strcpy(want.material, "custom");
  want.density = 8000;
  want.youngs_modulus = 190e9;
  assert_params_equal(&p, &want);
}

/* "aluminium, aluminium_730, ...": the library's names, in file order. */
static char *library_names(void)
{
  fpm_material *list;
  fpm_error e;
  char *s = calloc(1, 4096);
  int n, i;
  assert_non_null(s);
  assert_int_equal(fpm_materials(&list, &n, &e), FPM_OK);
  for (i = 0; i < n; i++) {
    if (i) strcat(s, ", ");
    strcat(s, list[i].name);
  }
  free(list);
  return s;
}

static void test_material_unknown(void **state)
{
  char *names = library_names(), *want1, *want, *base, *head;
  tmpfiles t;
  assert_memory_equal(names, "aluminium, aluminium_730, ", 26);
  want1 = cat3("t.yaml:3:13: link.material: expected one of the materials in "
               "configs/materials.yaml (",
               names, ") or custom, got 'unobtainium'");
  expect_body_error(state, "link:\n  material: unobtainium\n", want1);
  want = cat3("--set 'link.material=Steel': link.material: expected one of the materials in "
              "configs/materials.yaml (",
              names, ") or custom, got 'Steel'");
  expect_set_error(state, "link.material=Steel", want);
  free(want);
  /* An unknown name in a base is an error even if the file overrides it. */
  tmp_init(&t);
  head = cat3("base: ", dir_of(state), "/paper.yaml\n");
  base = cat3(head, "link:\n  material: unobtainium\n", "");
  tmp_add(&t, "base.yaml", base);
  tmp_add(&t, "child.yaml", "base: base.yaml\nlink:\n  material: steel\n");
  want = cat3("base.yaml:3:13: link.material: expected one of the materials in "
              "configs/materials.yaml (",
              names, ") or custom, got 'unobtainium'");
  expect_file_error(&t, t.names[1], want);
  free(want);
  free(want1);
  free(head);
  free(base);
  free(names);
}

/* Every entry is complete and loads; the paper's own materials. */
static void test_material_library(void **state)
{
  static const char *const required[] = {
    "aluminium", "aluminium_730", "steel",           "titanium", "magnesium",
    "beryllium", "cfrp_ud",       "silicon_carbide", "alumina",  NULL};
  fpm_material *list, al, al730;
  fpm_error e;
  fpm_config *c;
  int n, i, j;
  assert_int_equal(fpm_materials(&list, &n, &e), FPM_OK);
  for (j = 0; required[j]; j++) {
    for (i = 0; i < n && strcmp(list[i].name, required[j]) != 0; i++)
      continue;
    if (i == n) fprintf(stderr, "the library lacks %s\n", required[j]);
    assert_true(i < n);
  }
  for (i = 0; i < n; i++) {
    char set[96];
    const char *sets[1];
    fpm_params p;
    assert_true(list[i].density > 0 && list[i].density < 1e5);
    assert_true(list[i].youngs_modulus > 0 && list[i].youngs_modulus < 1e13);
    assert_true(list[i].yield_strength > 0 && list[i].yield_strength < 1e11);
    assert_true(strlen(list[i].source) > 10);
    snprintf(set, sizeof set, "link.material=%s", list[i].name);
    sets[0] = set;
    p = paper_with(state, "", sets, 1);
    assert_string_equal(p.material, list[i].name);
    assert_material(&p, list[i].name);
  }
  free(list);
  /* paper.yaml gives the values of its material, aluminium, again. */
  al = lib_material("aluminium");
  c = load_file(dir_of(state), "paper.yaml", NULL, 0);
  assert_string_equal(fpm_config_params(c)->material, "aluminium");
  assert_true(al.density == 2770 && al.youngs_modulus == 73e9 && al.yield_strength == 276e6);
  assert_material(fpm_config_params(c), "aluminium");
  fpm_config_free(c);
  /* The fictitious 730 GPa aluminium differs only in E (Fig. 4). */
  al730 = lib_material("aluminium_730");
  assert_true(al730.youngs_modulus == 730e9);
  assert_memory_equal(&al730.density, &al.density, sizeof al.density);
  assert_memory_equal(&al730.yield_strength, &al.yield_strength, sizeof al.yield_strength);
}

/* A library that fails its checks says so (an edit to materials.yaml). */
static void test_material_library_errors(void **state)
{
  static const char *const cases[][2] = {
    {"steel: {density: 7850, youngs_modulus: 205e9, yield_strength: 710e6}\n",
     "configs/materials.yaml:1:8: steel.source: missing required value (the handbook or "
     "datasheet of the values)"},
    {"steel: {youngs_modulus: 205e9, yield_strength: 710e6, source: s}\n",
     "configs/materials.yaml:1:8: steel.density: missing required value (a number > 0 "
     "[kg/m^3])"},
    {"steel: {density: 7850x, youngs_modulus: 205e9, yield_strength: 710e6, source: s}\n",
     "configs/materials.yaml:1:18: steel.density: expected a number > 0 [kg/m^3], got "
     "'7850x'"},
    {"steel: {density: 7850, youngs_modulus: 0, yield_strength: 710e6, source: s}\n",
     "configs/materials.yaml:1:40: steel.youngs_modulus: expected a number > 0 [Pa], got '0'"},
    {"steel: {density: 7850, youngs_modulus: 205e9, yield_strength: \"710e6\", source: s}\n",
     "configs/materials.yaml:1:63: steel.yield_strength: expected a number > 0 [Pa], got "
     "'\"710e6\"' (a quoted string)"},
    {"steel: {density: 1, youngs_modulus: 1, yield_strength: 1, source: s, colour: grey}\n",
     "configs/materials.yaml:1:70: steel.colour: unknown key (the keys of a material are: "
     "density, youngs_modulus, yield_strength, source)"},
    {"steel: {density: 1, youngs_modulus: 1, yield_strength: 1, source: [a]}\n",
     "configs/materials.yaml:1:67: steel.source: expected a text of 1 to 319 bytes without "
     "control characters, got a sequence of 1 item"},
    {"steel: 3\n",
     "configs/materials.yaml:1:8: steel: expected a mapping of keys (density, youngs_modulus, "
     "yield_strength, source), got '3'"},
    {"a: {density: 1, youngs_modulus: 1, yield_strength: 1, source: s}\n"
     "a: {density: 1, youngs_modulus: 1, yield_strength: 1, source: s}\n",
     "configs/materials.yaml:2:1: a: duplicate material (first at line 1, column 1)"},
    {"custom: {density: 1, youngs_modulus: 1, yield_strength: 1, source: s}\n",
     "configs/materials.yaml:1:1: custom: not a material name (link.material: custom means "
     "no library values)"},
    {"st eel: {density: 1, youngs_modulus: 1, yield_strength: 1, source: s}\n",
     "configs/materials.yaml:1:1: material name: expected a name of 1 to 63 letters, digits, "
     "'_', '-' or '.', got 'st eel'"},
    {"- 1\n",
     "configs/materials.yaml:1:1: material library: expected a mapping of material names to "
     "entries, got a sequence of 1 item"},
    {"steel: [\n",
     "configs/materials.yaml:2:1: YAML syntax error: did not find expected node content "
     "(while parsing a flow node at line 2, column 1)"},
  };
  const char *note = " (in the material library built into flexpm: fix "
                     "configs/materials.yaml and rebuild)";
  size_t i, len;
  const char *text = fpm_matlib_text(&len);
  fpm_ydoc *lib;
  fpm_error e;
  (void)state;
  assert_int_equal(fpm_matlib_parse(text, len, &lib, &e), FPM_OK);
  fpm_ydoc_free(lib);
  for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char *want = cat3(cases[i][1], note, "");
    lib = (fpm_ydoc *)1;
    assert_int_equal(fpm_matlib_parse(cases[i][0], strlen(cases[i][0]), &lib, &e), FPM_ERR_CONFIG);
    assert_null(lib);
    assert_string_equal(e.msg, want);
    free(want);
  }
}

/* The printed config of a material with overrides reproduces it. */
static void test_round_trip_material(void **state)
{
  const char *sets[] = {"link.yield_strength=3.0000000000000004e8"};
  fpm_params p = paper_with(state,
                            "link:\n  material: cfrp_ud\n  youngs_modulus: "
                            "1.2345678901234567e11\n",
                            sets, 1);
  char *text = round_trip(&p);
  assert_non_null(strstr(text, "\n  material: \"cfrp_ud\"  # "));
  assert_non_null(strstr(text, "\n  youngs_modulus: 123456789012.34567  # "));
  free(text);
}

static void test_bad_arguments(void **state)
{
  fpm_error e;
  fpm_config *c;
  const char *sets[] = {NULL};
  (void)state;
  assert_int_equal(fpm_config_load_string("", "x", NULL, 0, NULL, &e), FPM_ERR_ARG);
  assert_int_equal(fpm_config_load_string(NULL, "x", NULL, 0, &c, &e), FPM_ERR_ARG);
  assert_int_equal(fpm_config_load_string("", "x", sets, 1, &c, &e), FPM_ERR_ARG);
  assert_int_equal(fpm_config_load(NULL, NULL, 0, &c, NULL), FPM_ERR_ARG);
  assert_int_equal(fpm_config_write_yaml(NULL, stdout), -1);
}

int main(int argc, char **argv)
{
  char cwd[4096], *dir;
  int rc;
  if (argc != 2 || !getcwd(cwd, sizeof cwd)) {
    fprintf(stderr, "usage: %s CONFIG_DIR\n", argv[0]);
    return 2;
  }
  /* Bases in temporary files name paper.yaml by an absolute path. */
  dir = argv[1][0] == '/' ? cat3(argv[1], "", "") : cat3(cwd, "/", argv[1]);
  {
    const struct CMUnitTest tests[] = {
      cmocka_unit_test_prestate(test_paper_defaults, dir),
      cmocka_unit_test_prestate(test_paper_equals_c_defaults, dir),
      cmocka_unit_test_prestate(test_case_configs, dir),
      cmocka_unit_test_prestate(test_source_text, dir),
      cmocka_unit_test_prestate(test_names, dir),
      cmocka_unit_test_prestate(test_set_overrides, dir),
      cmocka_unit_test_prestate(test_set_block_sequence, dir),
      cmocka_unit_test_prestate(test_set_validated, dir),
      cmocka_unit_test_prestate(test_set_bad_syntax, dir),
      cmocka_unit_test_prestate(test_set_unknown_key, dir),
      cmocka_unit_test_prestate(test_round_trip_paper, dir),
      cmocka_unit_test_prestate(test_round_trip_odd, dir),
      cmocka_unit_test_prestate(test_write_odd_label, dir),
      cmocka_unit_test_prestate(test_servo_keys_round_trip, dir),
      cmocka_unit_test_prestate(test_servo_key_errors, dir),
      cmocka_unit_test_prestate(test_round_trip_degrees, dir),
      cmocka_unit_test_prestate(test_err_unknown_key, dir),
      cmocka_unit_test_prestate(test_err_unknown_section, dir),
      cmocka_unit_test_prestate(test_err_duplicate_key, dir),
      cmocka_unit_test_prestate(test_err_wrong_type, dir),
      cmocka_unit_test_prestate(test_err_lax_numbers, dir),
      cmocka_unit_test_prestate(test_err_integer_expected, dir),
      cmocka_unit_test_prestate(test_err_modes_range, dir),
      cmocka_unit_test_prestate(test_err_negative_length, dir),
      cmocka_unit_test_prestate(test_err_zero_mass, dir),
      cmocka_unit_test_prestate(test_err_other_bounds, dir),
      cmocka_unit_test_prestate(test_err_a1_a2, dir),
      cmocka_unit_test_prestate(test_err_patch_outside, dir),
      cmocka_unit_test_prestate(test_err_other_relations, dir),
      cmocka_unit_test_prestate(test_err_bad_enum, dir),
      cmocka_unit_test_prestate(test_err_bad_bool, dir),
      cmocka_unit_test_prestate(test_err_sequence_length, dir),
      cmocka_unit_test_prestate(test_err_missing_required, dir),
      cmocka_unit_test_prestate(test_err_yaml_syntax, dir),
      cmocka_unit_test_prestate(test_err_unsupported_yaml, dir),
      cmocka_unit_test_prestate(test_err_missing_file, dir),
      cmocka_unit_test_prestate(test_err_base_cycle, dir),
      cmocka_unit_test_prestate(test_err_base_depth, dir),
      cmocka_unit_test_prestate(test_err_in_base_file, dir),
      cmocka_unit_test_prestate(test_err_messages_are_clean, dir),
      cmocka_unit_test_prestate(test_material_supplies_values, dir),
      cmocka_unit_test_prestate(test_material_explicit_override, dir),
      cmocka_unit_test_prestate(test_material_base_and_child, dir),
      cmocka_unit_test_prestate(test_material_set, dir),
      cmocka_unit_test_prestate(test_material_unknown, dir),
      cmocka_unit_test_prestate(test_material_library, dir),
      cmocka_unit_test_prestate(test_material_library_errors, dir),
      cmocka_unit_test_prestate(test_round_trip_material, dir),
      cmocka_unit_test_prestate(test_bad_arguments, dir),
    };
    rc = cmocka_run_group_tests(tests, NULL, NULL);
  }
  free(dir);
  return rc;
}
