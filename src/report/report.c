/* report.c — `flexpm report`: find out what a results directory holds
 * and write its report with the writer of that kind (report_sim.c,
 * report_opt.c, report_sweep.c).  The writers' shared pieces are in
 * helpers.c. */
#include "flexpm/report.h"

#include <stdio.h>
#include <sys/stat.h>
#include <time.h>

#include "flexpm/clock.h"
#include "report_impl.h"

/* The kinds of results directory, told apart by the file each one holds.
 * An optimization and a sweep also hold simulations: they come first. */
static const struct {
  const char *file;
  fpm_status (*write)(const char *dir, const char *html, fpm_error *err);
} kinds[] = {
  {"optimum.json", fpm_report_optimization},
  {"sweep.json", fpm_report_sweep},
  {"summary.json", fpm_report_simulation},
};

fpm_status fpm_report_write(const char *dir, const char *html_path, fpm_error *err)
{
  struct stat sb;
  time_t when; /* a bad SOURCE_DATE_EPOCH fails before any work */
  fpm_status st = fpm_clock_epoch(&when, err);
  if (st != FPM_OK) return st;
  if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
    return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0, "report: '%s' is not a directory", dir);
  for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++)
    if (fpm_rp_exists(dir, kinds[k].file)) return kinds[k].write(dir, html_path, err);
  return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                       "report: '%s' holds no flexpm results (expected optimum.json, sweep.json "
                       "or summary.json)",
                       dir);
}
