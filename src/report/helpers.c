/* helpers.c — what the report writers for simulations, optimizations,
 * sweeps and the paper reproduction share (report_impl.h): reading result
 * files, the metrics as a reader sees them (units, "never"), provenance,
 * and simulating a design again. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "flexpm/clock.h"
#include "flexpm/files.h"
#include "flexpm/recorder.h"
#include "fpm_version.h"
#include "report_impl.h"

/* ---- result files --------------------------------------------------------- */

int fpm_rp_exists(const char *dir, const char *name)
{
  char *path = fpm_path_printf("%s/%s", dir, name);
  struct stat sb;
  int yes = path && stat(path, &sb) == 0;
  free(path);
  return yes;
}

fpm_status fpm_rp_read_json(const char *dir, const char *name, cJSON **out, fpm_error *err)
{
  char *path = fpm_path_printf("%s/%s", dir, name), *text = NULL;
  size_t len;
  fpm_status st = FPM_OK;
  *out = NULL;
  int e = path ? fpm_file_read_max(path, (size_t)FPM_MAX_RESULT_BYTES, &text, &len, NULL) : ENOMEM;
  if (e) {
    st = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0, "cannot read '%s/%s': %s", dir, name,
                       fpm_file_strerror(e));
  } else if (!(*out = cJSON_Parse(text)) || !cJSON_IsObject(*out)) {
    cJSON_Delete(*out);
    *out = NULL;
    st = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0, "'%s' is not a flexpm JSON result", path);
  }
  free(text);
  free(path);
  return st;
}

fpm_status fpm_rp_input(fpm_status st, fpm_error *err)
{
  if (st != FPM_ERR_IO) return st;
  if (err) err->status = FPM_ERR_CONFIG;
  return FPM_ERR_CONFIG;
}

double fpm_rp_num(const cJSON *o, const char *key)
{
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
  return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

const char *fpm_rp_str(const cJSON *o, const char *key)
{
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
  return cJSON_IsString(v) ? v->valuestring : "";
}

/* ---- metrics as a reader sees them ------------------------------------------ */

typedef struct {
  const char *name, *label, *unit;
  double scale;
} metric_unit;

static const metric_unit units[] = {
  {"settling_time", "Settling time", "ms", 1e3},
  {"residual_rms", "Residual vibration (RMS after the move)", "µm", 1e6},
  {"settling_surrogate", "Settling surrogate", "", 1.0},
  {"peak_voltage", "Peak PZT voltage (commanded)", "V", 1.0},
  {"peak_force", "Peak actuator force", "N", 1.0},
  {"peak_stress", "Peak bending stress", "MPa", 1e-6},
  {"peak_deflection", "Peak tip deflection", "mm", 1e3},
  {"peak_compression", "Peak axial compression", "N", 1.0},
  {"moving_mass", "Moving mass", "kg", 1.0},
  {"min_damping_ratio", "Smallest closed-loop damping ratio", "", 1.0},
};

const char *const fpm_rp_summary_metrics[] = {"settling_time", "residual_rms", "peak_voltage",
                                              "peak_force",    "peak_stress",  "moving_mass"};
const int fpm_rp_nsummary_metrics = 6;

static const metric_unit *unit_of(const char *metric)
{
  for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
    if (strcmp(units[i].name, metric) == 0) return &units[i];
  return NULL;
}

double fpm_rp_metric_scale(const char *metric, const char **unit)
{
  const metric_unit *u = unit_of(metric);
  if (unit) *unit = u ? u->unit : "";
  return u ? u->scale : 1.0;
}

const char *fpm_rp_metric_label(const char *metric)
{
  const metric_unit *u = unit_of(metric);
  return u ? u->label : metric;
}

void fpm_rp_metric_text(const char *metric, double v, char *buf, size_t size)
{
  const metric_unit *u = unit_of(metric);
  /* A move that never settles has no settling time (null in the JSON). */
  if (strcmp(metric, "settling_time") == 0 && !isfinite(v))
    snprintf(buf, size, "never");
  else if (!isfinite(v))
    snprintf(buf, size, "—");
  else if (u && u->unit[0])
    snprintf(buf, size, "%.4g %s", v * u->scale, u->unit);
  else
    snprintf(buf, size, "%.4g", u ? v * u->scale : v);
}

void fpm_rp_metric_table(fpm_doc *d, const char *const *metrics, int nm, const char *const *design,
                         const double *const *values, int nd)
{
  const char *head[8] = {"metric"};
  char cell[8][64];
  const char *row[8];
  if (nd > 6) nd = 6;
  for (int k = 0; k < nd; k++)
    head[1 + k] = design[k];
  head[1 + nd] = "change";
  fpm_doc_table(d, nd + 2, head);
  for (int i = 0; i < nm; i++) {
    row[0] = fpm_rp_metric_label(metrics[i]);
    for (int k = 0; k < nd; k++) {
      fpm_rp_metric_text(metrics[i], values[k][i], cell[k], sizeof cell[k]);
      row[1 + k] = cell[k];
    }
    double a = values[0][i], b = values[nd - 1][i];
    if (isfinite(a) && isfinite(b) && a != 0.0)
      snprintf(cell[nd], sizeof cell[nd], "%+.1f %%", 100 * (b - a) / fabs(a));
    else
      snprintf(cell[nd], sizeof cell[nd], "—");
    row[1 + nd] = cell[nd];
    fpm_doc_row(d, row);
  }
  fpm_doc_table_end(d);
}

/* ---- provenance ------------------------------------------------------------------ */

/* The report's date: SOURCE_DATE_EPOCH if set (checked by fpm_report_write
 * and fpm_report_reproduce_paper before any work), else now. */
static void report_date(char *buf, size_t size)
{
  time_t t;
  if (fpm_clock_epoch(&t, NULL) != FPM_OK) t = time(NULL);
  fpm_clock_utc(t, FPM_CLOCK_REPORT, buf, size);
}

void fpm_rp_provenance(fpm_doc *d, const char *const *settings, int nsettings,
                       const char *const *text_titles, const char *const *texts, int ntexts)
{
  static const char *const head[] = {"setting", "value"};
  char date[64];
  report_date(date, sizeof date);
  fpm_doc_section(d, "provenance", "Provenance");
  fpm_doc_table(d, 2, head);
  fpm_doc_row(d, (const char *const[]){"flexpm version", FPM_VERSION});
  fpm_doc_row(d, (const char *const[]){"report written", date});
  for (int i = 0; i < nsettings; i++)
    fpm_doc_row(d, settings + 2 * i);
  fpm_doc_table_end(d);
  for (int i = 0; i < ntexts; i++)
    if (texts[i] && texts[i][0]) fpm_doc_details(d, text_titles[i], texts[i]);
}

int fpm_rp_solver_rows(const fpm_params *p, char cells[][2][128])
{
  snprintf(cells[0][0], 128, "integrator");
  snprintf(cells[0][1], 128, "SUNDIALS CVODES BDF, dense direct solver; %s formulation",
           p->formulation == FPM_FORM_MULTIPLIERS ? "multipliers (Eq. 18)" : "embedded");
  snprintf(cells[1][0], 128, "tolerances");
  snprintf(cells[1][1], 128, "rtol %g, atol %g, at most %ld steps per output interval", p->rtol,
           p->atol, p->max_steps);
  snprintf(cells[2][0], 128, "model");
  snprintf(cells[2][1], 128, "r = %d modes, kinetic energy %s, γ %s", p->modes,
           p->kinetic_energy == FPM_KE_FULL ? "full" : "paper (Eq. 16)",
           p->gamma == FPM_GAMMA_EXACT ? "exact" : "paper ((j + 1/4)π)");
  snprintf(cells[3][0], 128, "samples");
  snprintf(cells[3][1], 128, "horizon %g s, output every %g s", p->horizon, p->output_dt);
  return FPM_RP_SOLVER_ROWS;
}

static double meta_num(const char *path, const char *key)
{
  char *v = NULL;
  fpm_error e;
  double x = fpm_recorder_read_meta(path, key, &v, &e) == FPM_OK && v ? strtod(v, NULL) : NAN;
  free(v);
  return x;
}

int fpm_rp_parallel_row(const char *dir, const char *db, char cells[2][256])
{
  char *path = fpm_rp_exists(dir, db) ? fpm_path_printf("%s/%s", dir, db) : NULL;
  double ranks = path ? meta_num(path, "ranks") : NAN, wall = NAN, serial = NAN, eff = NAN,
         up = NAN, cpus = NAN;
  if (path && isfinite(ranks)) {
    wall = meta_num(path, "wall_s");
    serial = meta_num(path, "serial_estimate_s");
    eff = meta_num(path, "parallel_efficiency");
    up = meta_num(path, "mpi_startup_s");
    cpus = meta_num(path, "rank_cpus");
  }
  free(path);
  /* A serial run has no row: its report holds no time, so a study resumed
   * after a kill reports like an uninterrupted one (tests/faults). */
  if (!isfinite(ranks) || ranks <= 1 || !isfinite(wall)) return 0;
  snprintf(cells[0], 256, "run");
  char per[64] = "";
  if (isfinite(cpus))
    snprintf(per, sizeof per, "; %.0f CPU%s for rank 0", cpus, cpus == 1 ? "" : "s");
  snprintf(cells[1], 256,
           "%.0f ranks, %.1f s; parallel efficiency %.2f = %.1f s on one rank "
           "(estimated from the work measured on every rank) / (%.0f × %.1f s); MPI start-up "
           "%.2f s%s",
           ranks, wall, eff, serial, ranks, wall, up, per);
  return 1;
}

/* ---- simulating again ------------------------------------------------------------ */

static fpm_status simulate_config(fpm_config *c, fpm_trace *t, fpm_params *p, fpm_error *err)
{
  if (p) *p = *fpm_config_params(c);
  fpm_status st = fpm_trace_simulate(fpm_config_params(c), t, err);
  fpm_config_free(c);
  return st;
}

fpm_status fpm_rp_simulate_file(const char *path, const char *const *sets, int nsets, fpm_trace *t,
                                fpm_params *p, fpm_error *err)
{
  fpm_config *c;
  memset(t, 0, sizeof *t);
  fpm_status st = fpm_config_load(path, sets, nsets, &c, err);
  return st ? st : simulate_config(c, t, p, err);
}
