/* figure.h — a 2-D line/bar figure described in memory and rendered to SVG
 * text with PLplot's native svg driver.  The report stage builds figures
 * from result data; nothing here knows about manipulators.
 *
 * Text (titles, labels, legends) is UTF-8; PLplot writes every character
 * as an XML character reference, so no label can become markup.  A NaN in
 * a series breaks its line there.  PLplot keeps global stream state, so
 * figures must be rendered from one thread at a time. */
#ifndef FPM_REPORT_FIGURE_H
#define FPM_REPORT_FIGURE_H

#include "flexpm/status.h"

typedef struct fpm_figure fpm_figure;

/* Lines, markers only, or a solid line with a marker at every point. */
typedef enum {
  FPM_FIG_SOLID,
  FPM_FIG_DASHED,
  FPM_FIG_DOTTED,
  FPM_FIG_POINTS,
  FPM_FIG_LINE_POINTS
} fpm_fig_style;

fpm_status fpm_figure_create(const char *title, const char *xlabel, const char *ylabel,
                             fpm_figure **out, fpm_error *err);
void fpm_figure_free(fpm_figure *f);

/* Logarithmic axes (non-positive values are then left out). */
void fpm_figure_set_log(fpm_figure *f, int logx, int logy);

/* A series of n points (copied).  An empty label keeps it out of the legend. */
fpm_status fpm_figure_add_line(fpm_figure *f, const char *label, const double *x, const double *y,
                               int n, fpm_fig_style style, fpm_error *err);
/* A shaded vertical strip x0 ≤ x ≤ x1 (the PZT patch on a map). */
fpm_status fpm_figure_add_band(fpm_figure *f, double x0, double x1, const char *label,
                               fpm_error *err);
/* A dashed horizontal line at y (a settling band, a zero line). */
fpm_status fpm_figure_add_hline(fpm_figure *f, double y, const char *label, fpm_error *err);
/* A bar chart: one bar per category (a bar of NaN is drawn as "failed").
 * A figure holds either bars or lines. */
fpm_status fpm_figure_add_bars(fpm_figure *f, const char *label, const char *const *categories,
                               const double *values, int n, fpm_error *err);

/* Render to a NUL-terminated SVG document (malloc'd, *svg) of w × h user
 * units. */
fpm_status fpm_figure_svg(const fpm_figure *f, int w, int h, char **svg, fpm_error *err);

#endif
