/* cmd_gradcheck.c — `flexpm gradcheck`: metric gradients from forward
 * sensitivities against central finite differences. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/json.h"
#include "cli.h"
#include "flexpm/gradcheck.h"

static const char usage[] =
  "flexpm gradcheck CONFIG --params p1,p2,... [--metrics m1,m2,...] [--tol T] [--step H]\n"
  "                 [--order 2|4|6] [--rtol R] [--atol A] [--json] [--set section.key=value ...]";

static const char help[] =
  "For each metric and design parameter, print the analytic derivative (one run\n"
  "with CVODES forward sensitivities), a central finite difference (runs at\n"
  "p +- h, +- 2h, +- 3h for the stencil of order 6, h = H |p|), the absolute\n"
  "and the relative error.  Exit status 1 if a relative error exceeds T where\n"
  "the metric is differentiable (a metric that is not, e.g. a settling time\n"
  "that may jump, is reported with the reason and not checked).\n"
  "\n"
  "  --params     design parameters (config keys): pzt.a1, pzt.a2, control.kp,\n"
  "               control.kd, pzt.kf, link.width, link.thickness,\n"
  "               link.youngs_modulus, link.density, manipulator.platform_mass,\n"
  "               manipulator.slider_mass, control.ki, control.derivative_filter_tau,\n"
  "               pzt.amplifier_tau (the last three where they are > 0)\n"
  "  --metrics    settling_time, residual_rms, settling_surrogate, peak_voltage,\n"
  "               peak_force, peak_stress, peak_deflection, moving_mass,\n"
  "               eq34_margin_1 ... eq34_margin_8 (default: all but the margins of\n"
  "               modes beyond model.modes)\n"
  "  --tol T      relative-error threshold (default 1e-4)\n"
  "  --step H     relative finite-difference step (default 1e-3)\n"
  "  --order N    2: (f(p+h) - f(p-h))/2h; 4 or 6 (default): Richardson extrapolated\n"
  "  --rtol R, --atol A  integrator tolerances for every run (default 1e-12, 1e-16:\n"
  "               the differences divide the integration error by h)\n"
  "  --json       JSON instead of the table\n";

/* A finite number in (lo, hi]; prints the problem and returns −1. */
static int number_arg(const char *opt, const char *v, double lo, double hi, double *out)
{
  char *end;
  errno = 0;
  double x = v ? strtod(v, &end) : 0.0;
  if (!v || end == v || *end || errno || !isfinite(x) || !(x > lo) || !(x <= hi)) {
    char cut[FPM_CLI_CUT];
    fprintf(stderr, "flexpm gradcheck: %s expects a number > %g and <= %g, got '%s'\n", opt, lo, hi,
            fpm_cli_cut(v ? v : "", cut));
    return -1;
  }
  *out = x;
  return 0;
}

typedef struct {
  const char *params, *metrics;
  double rtol, atol;
  fpm_gradcheck_opts o;
} gc_opts;

/* Take the gradcheck options out of argv, leaving the common ones. */
static int take_options(int *argc, char **argv, gc_opts *g)
{
  const char *v;
  double x;
  int r;
  if ((r = fpm_cli_take("gradcheck", argc, argv, "--params", 1, &g->params)) < 0 ||
      (r = fpm_cli_take("gradcheck", argc, argv, "--metrics", 1, &g->metrics)) < 0)
    return -1;
  const struct {
    const char *name;
    double lo, hi;
    double *out;
  } nums[] = {{"--tol", 0.0, 1.0, &g->o.tol},
              {"--step", 0.0, 0.1, &g->o.step},
              {"--rtol", 0.0, 0.1, &g->rtol},
              {"--atol", 0.0, 1.0, &g->atol},
              {"--order", 0.0, 6.0, &x}};
  for (size_t k = 0; k < sizeof nums / sizeof nums[0]; k++) {
    if ((r = fpm_cli_take("gradcheck", argc, argv, nums[k].name, 1, &v)) < 0) return -1;
    if (r && number_arg(nums[k].name, v, nums[k].lo, nums[k].hi, nums[k].out) != 0) return -1;
    if (r && nums[k].out == &x) {
      if (x != 2 && x != 4 && x != 6) {
        char cut[FPM_CLI_CUT];
        fprintf(stderr, "flexpm gradcheck: --order expects 2, 4 or 6, got '%s'\n",
                fpm_cli_cut(v, cut));
        return -1;
      }
      g->o.order = (int)x;
    }
  }
  return 0;
}

static void print_table(const fpm_gradcheck_result *r, const fpm_gradcheck_opts *o)
{
  printf("%-20s %-26s %14s %14s %9s %9s %9s  %s\n", "metric", "parameter", "analytic", "fd",
         "fd step", "abs err", "rel err", "status");
  for (int j = 0; j < r->nm; j++)
    for (int k = 0; k < r->np; k++) {
      const fpm_gradcheck_entry *e = &r->e[j][k];
      printf("%-20s %-26s %+14.7e %+14.7e %9.2e %9.2e %9.2e  %s%s%s\n",
             fpm_metric_name(r->metrics[j]), fpm_design_info_of(r->params[k])->name, e->analytic,
             e->fd, e->step, e->abs_err, e->rel_err,
             !e->checked ? "not checked"
               : e->pass ? "ok"
                         : "FAIL",
             e->note[0] ? ": " : "", e->note);
    }
  int checked = 0;
  for (int j = 0; j < r->nm; j++)
    for (int k = 0; k < r->np; k++)
      checked += r->e[j][k].checked;
  printf("%d of %d checked entries exceed the tolerance %g (%d not checked); worst relative "
         "error %.3g\n",
         r->failures, checked, o->tol, r->nm * r->np - checked, r->worst_rel);
}

static void print_json(const fpm_gradcheck_result *r, const fpm_gradcheck_opts *o, const char *name,
                       double rtol, double atol)
{
  cJSON *j = cJSON_CreateObject(), *list;
  cJSON_AddStringToObject(j, "config_name", name);
  cJSON_AddNumberToObject(j, "tolerance", o->tol);
  cJSON_AddNumberToObject(j, "relative_step", o->step);
  cJSON_AddNumberToObject(j, "stencil_order", o->order);
  cJSON_AddNumberToObject(j, "rtol", rtol);
  cJSON_AddNumberToObject(j, "atol", atol);
  list = cJSON_AddArrayToObject(j, "entries");
  for (int m = 0; m < r->nm; m++)
    for (int k = 0; k < r->np; k++) {
      const fpm_gradcheck_entry *e = &r->e[m][k];
      cJSON *x = cJSON_CreateObject();
      cJSON_AddStringToObject(x, "metric", fpm_metric_name(r->metrics[m]));
      cJSON_AddStringToObject(x, "parameter", fpm_design_info_of(r->params[k])->name);
      if (r->defined[m])
        cJSON_AddNumberToObject(x, "value", r->values[m]);
      else
        cJSON_AddNullToObject(x, "value");
      cJSON_AddNumberToObject(x, "analytic", e->analytic);
      cJSON_AddNumberToObject(x, "fd", e->fd);
      cJSON_AddNumberToObject(x, "fd_step", e->step);
      cJSON_AddNumberToObject(x, "abs_error", e->abs_err);
      cJSON_AddNumberToObject(x, "rel_error", e->rel_err);
      cJSON_AddBoolToObject(x, "checked", e->checked);
      if (e->checked)
        cJSON_AddBoolToObject(x, "pass", e->pass);
      else
        cJSON_AddNullToObject(x, "pass");
      cJSON_AddStringToObject(x, "note", e->note);
      cJSON_AddItemToArray(list, x);
    }
  cJSON_AddNumberToObject(j, "failures", r->failures);
  cJSON_AddNumberToObject(j, "worst_rel_error", r->worst_rel);
  char *text = fpm_json_print(j, 1);
  if (text) puts(text);
  free(text);
  cJSON_Delete(j);
}

static int default_metrics(int r, int *out)
{
  int n = 0;
  for (int k = 0; k < FPM_M_EQ34_MARGIN; k++)
    out[n++] = k;
  for (int j = 0; j < r; j++)
    out[n++] = FPM_M_EQ34_MARGIN + j;
  return n;
}

int fpm_cmd_gradcheck(int argc, char **argv)
{
  gc_opts g = {.params = NULL, .metrics = NULL, .rtol = 1e-12, .atol = 1e-16};
  fpm_gradcheck_opts_default(&g.o);
  if (fpm_cli_has_help(argc, argv)) {
    printf("usage: %s\n\n%s", usage, help);
    return 0;
  }
  if (take_options(&argc, argv, &g) != 0) return 2;
  fpm_cli_args a;
  fpm_config *cfg = NULL;
  const fpm_cli_command c = {"gradcheck", usage, help, FPM_OPT_JSON};
  int rc = fpm_cli_begin(&c, argc, argv, &a, &cfg);
  if (rc >= 0) return rc;
  fpm_params p = *fpm_config_params(cfg);
  p.rtol = g.rtol;
  p.atol = g.atol;
  int params[FPM_NDESIGN], metrics[FPM_NMETRICS], np, nm;
  if (!g.params) {
    fprintf(stderr, "flexpm gradcheck: --params is required\nusage: %s\n", usage);
    fpm_config_free(cfg);
    return 2;
  }
  np = fpm_cli_parse_list("gradcheck", g.params, fpm_design_find, params, FPM_NDESIGN, "parameter");
  nm = g.metrics
    ? fpm_cli_parse_list("gradcheck", g.metrics, fpm_metric_find, metrics, FPM_NMETRICS, "metric")
    : default_metrics(p.modes, metrics);
  if (np < 0 || nm < 0) {
    fpm_config_free(cfg);
    return 2;
  }
  fpm_gradcheck_result *res = malloc(sizeof *res);
  fpm_error err;
  fpm_error_clear(&err);
  fpm_status st = res ? fpm_gradcheck(&p, params, np, metrics, nm, &g.o, res, &err)
                      : fpm_error_set(&err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (st == FPM_OK) {
    if (a.json)
      print_json(res, &g.o, fpm_config_name(cfg), p.rtol, p.atol);
    else
      print_table(res, &g.o);
    rc = res->failures ? 1 : 0;
  } else {
    rc = fpm_cli_fail("gradcheck", st, &err);
  }
  free(res);
  fpm_config_free(cfg);
  return rc;
}
