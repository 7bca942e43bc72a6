/* figure.c — figures kept in memory and drawn with PLplot's svg driver
 * (figure.h).  The SVG goes into an open_memstream buffer that PLplot
 * writes and closes at plend1, so no temporary file is involved. */
#include "figure.h"

#include "flexpm/files.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

enum kind { K_LINE, K_BAND, K_HLINE, K_BARS };

/* The marker of FPM_FIG_POINTS, in the plot and its legend. */
#define POINT_GLYPH "●"

typedef struct {
  enum kind kind;
  char *label;
  fpm_fig_style style;
  int n;
  double *x, *y; /* K_LINE, K_BARS (y only); K_BAND: x[0..1]; K_HLINE: y[0] */
  char **cats;   /* K_BARS */
} series;

struct fpm_figure {
  char *title, *xlabel, *ylabel;
  int logx, logy;
  series *s;
  int ns, cap;
};

/* cmap0 indices: data colours 1..8, then the band, the grid and the ink. */
enum { C_BG = 0, C_NDATA = 8, C_BAND = 13, C_GRID = 14, C_INK = 15 };
static const unsigned char palette[16][3] = {
  {255, 255, 255}, {31, 119, 180},  {214, 39, 40},   {44, 160, 44},
  {255, 127, 14},  {148, 103, 189}, {140, 86, 75},   {227, 119, 194},
  {23, 190, 207},  {127, 127, 127}, {188, 189, 34},  {0, 0, 0},
  {0, 0, 0},       {253, 233, 169}, {225, 225, 225}, {0, 0, 0}};

static fpm_status nomem(fpm_error *err)
{
  return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "figure: out of memory");
}

/* PLplot reads '#' as the start of an escape sequence; "##" is a '#'. */
static char *plain_text(const char *s)
{
  size_t n = 0;
  for (const char *p = s ? s : ""; *p; p++)
    n += *p == '#' ? 2 : 1;
  char *o = malloc(n + 1), *q = o;
  if (!o) return NULL;
  for (const char *p = s ? s : ""; *p; p++) {
    *q++ = *p;
    if (*p == '#') *q++ = '#';
  }
  *q = '\0';
  return o;
}

fpm_status fpm_figure_create(const char *title, const char *xlabel, const char *ylabel,
                             fpm_figure **out, fpm_error *err)
{
  fpm_figure *f = calloc(1, sizeof *f);
  *out = NULL;
  if (!f) return nomem(err);
  f->title = plain_text(title);
  f->xlabel = plain_text(xlabel);
  f->ylabel = plain_text(ylabel);
  if (!f->title || !f->xlabel || !f->ylabel) {
    fpm_figure_free(f);
    return nomem(err);
  }
  *out = f;
  return FPM_OK;
}

void fpm_figure_free(fpm_figure *f)
{
  if (!f) return;
  for (int i = 0; i < f->ns; i++) {
    series *s = &f->s[i];
    free(s->label);
    free(s->x);
    free(s->y);
    for (int k = 0; s->cats && k < s->n; k++)
      free(s->cats[k]);
    free(s->cats);
  }
  free(f->s);
  free(f->title);
  free(f->xlabel);
  free(f->ylabel);
  free(f);
}

void fpm_figure_set_log(fpm_figure *f, int logx, int logy)
{
  f->logx = logx;
  f->logy = logy;
}

/* A new zeroed series with a copy of the label, or NULL. */
static series *push(fpm_figure *f, enum kind kind, const char *label)
{
  if (f->ns == f->cap) {
    int cap = f->cap ? 2 * f->cap : 8;
    series *s = realloc(f->s, (size_t)cap * sizeof *s);
    if (!s) return NULL;
    f->s = s;
    f->cap = cap;
  }
  char *l = plain_text(label);
  if (!l) return NULL;
  series *s = &f->s[f->ns++];
  memset(s, 0, sizeof *s);
  s->kind = kind;
  s->label = l;
  return s;
}

static double *copy(const double *v, int n)
{
  double *c = malloc((size_t)(n > 0 ? n : 1) * sizeof *c);
  if (c && n > 0) memcpy(c, v, (size_t)n * sizeof *c);
  return c;
}

fpm_status fpm_figure_add_line(fpm_figure *f, const char *label, const double *x, const double *y,
                               int n, fpm_fig_style style, fpm_error *err)
{
  if (n < 0) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "figure: negative point count");
  series *s = push(f, K_LINE, label);
  if (!s) return nomem(err);
  s->style = style;
  s->n = n;
  s->x = copy(x, n);
  s->y = copy(y, n);
  return s->x && s->y ? FPM_OK : nomem(err);
}

fpm_status fpm_figure_add_band(fpm_figure *f, double x0, double x1, const char *label,
                               fpm_error *err)
{
  double v[2] = {fmin(x0, x1), fmax(x0, x1)};
  series *s = push(f, K_BAND, label);
  if (!s) return nomem(err);
  s->n = 2;
  s->x = copy(v, 2);
  return s->x ? FPM_OK : nomem(err);
}

fpm_status fpm_figure_add_hline(fpm_figure *f, double y, const char *label, fpm_error *err)
{
  series *s = push(f, K_HLINE, label);
  if (!s) return nomem(err);
  s->n = 1;
  s->y = copy(&y, 1);
  return s->y ? FPM_OK : nomem(err);
}

fpm_status fpm_figure_add_bars(fpm_figure *f, const char *label, const char *const *categories,
                               const double *values, int n, fpm_error *err)
{
  series *s = push(f, K_BARS, label);
  if (!s) return nomem(err);
  s->n = n;
  s->y = copy(values, n);
  s->cats = calloc((size_t)(n > 0 ? n : 1), sizeof *s->cats);
  if (!s->y || !s->cats) return nomem(err);
  for (int k = 0; k < n; k++)
    if (!(s->cats[k] = plain_text(categories[k]))) return nomem(err);
  return FPM_OK;
}

/* ---- rendering ---------------------------------------------------------------- */

typedef struct {
  double x0, x1, y0, y1;
} box;

/* A value as plotted: log10 on a log axis, NaN where it cannot be shown. */
static double axis_value(double v, int log)
{
  if (!isfinite(v)) return NAN;
  if (log) return v > 0 ? log10(v) : NAN;
  return v;
}

static void grow(double *lo, double *hi, double v)
{
  if (!isfinite(v)) return;
  if (v < *lo) *lo = v;
  if (v > *hi) *hi = v;
}

/* Widen an empty or degenerate interval so PLplot can draw an axis. */
static void settle_range(double *lo, double *hi, double pad)
{
  if (!(*lo <= *hi)) {
    *lo = 0.0;
    *hi = 1.0;
  } else if (*hi - *lo <= 1e-12 * fmax(fabs(*lo), fabs(*hi))) {
    double d = *lo != 0.0 ? 0.1 * fabs(*lo) : 1.0;
    *lo -= d;
    *hi += d;
  } else {
    double d = pad * (*hi - *lo);
    *lo -= d;
    *hi += d;
  }
}

static box data_box(const fpm_figure *f)
{
  box b = {INFINITY, -INFINITY, INFINITY, -INFINITY};
  for (int i = 0; i < f->ns; i++) {
    const series *s = &f->s[i];
    if (s->kind == K_LINE)
      for (int k = 0; k < s->n; k++) {
        double x = axis_value(s->x[k], f->logx), y = axis_value(s->y[k], f->logy);
        if (isfinite(x) && isfinite(y)) {
          grow(&b.x0, &b.x1, x);
          grow(&b.y0, &b.y1, y);
        }
      }
    else if (s->kind == K_HLINE)
      grow(&b.y0, &b.y1, axis_value(s->y[0], f->logy));
    else if (s->kind == K_BARS) {
      b.x0 = 0.0;
      b.x1 = s->n > 0 ? s->n : 1;
      grow(&b.y0, &b.y1, 0.0);
      for (int k = 0; k < s->n; k++)
        grow(&b.y0, &b.y1, s->y[k]);
    }
  }
  /* Markers at the ends of the x range would be cut in half. */
  int points = 0;
  for (int i = 0; i < f->ns; i++)
    points |= f->s[i].kind == K_LINE && f->s[i].style >= FPM_FIG_POINTS;
  settle_range(&b.x0, &b.x1, points ? 0.03 : 0.0);
  settle_range(&b.y0, &b.y1, 0.06);
  return b;
}

static PLINT line_style(fpm_fig_style s)
{
  return s == FPM_FIG_DASHED ? 3 : s == FPM_FIG_DOTTED ? 2 : 1;
}

/* The finite stretches of a series drawn as separate polylines. */
static void draw_line(const fpm_figure *f, const series *s, PLFLT *x, PLFLT *y)
{
  int m = 0;
  for (int k = 0; k <= s->n; k++) {
    double xv = k < s->n ? axis_value(s->x[k], f->logx) : NAN;
    double yv = k < s->n ? axis_value(s->y[k], f->logy) : NAN;
    if (isfinite(xv) && isfinite(yv)) {
      x[m] = xv;
      y[m++] = yv;
      continue;
    }
    if (s->style != FPM_FIG_POINTS && m > 1) plline(m, x, y);
    if ((s->style == FPM_FIG_POINTS || s->style == FPM_FIG_LINE_POINTS) && m > 0)
      plstring(m, x, y, POINT_GLYPH);
    m = 0;
  }
}

/* Bar series IDX of NBARS, side by side in each category; the category
 * names are written once, alternately on two lines so long names fit. */
static void draw_bars(const series *s, const box *b, int idx, int nbars)
{
  char text[64];
  double w = 0.7 / nbars, x0 = 0.15 + idx * w;
  for (int k = 0; k < s->n; k++) {
    PLFLT bx[4] = {k + x0, k + x0 + w, k + x0 + w, k + x0};
    if (isfinite(s->y[k])) {
      PLFLT by[4] = {0, 0, s->y[k], s->y[k]};
      plcol0(1 + idx % C_NDATA);
      plfill(4, bx, by);
      snprintf(text, sizeof text, "%.3g", s->y[k]);
    } else {
      snprintf(text, sizeof text, "n/a");
    }
    plcol0(C_INK);
    double yv = isfinite(s->y[k]) ? fmax(s->y[k], 0.0) : 0.0;
    plschr(0.0, nbars > 2 ? 0.6 : 0.75);
    plptex(k + x0 + w / 2, yv + 0.02 * (b->y1 - b->y0), 1.0, 0.0, 0.5, text);
    plschr(0.0, 0.9);
    if (idx == 0) plmtex("b", 1.5 + 1.2 * (k % 2), (k + 0.5) / s->n, 0.5, s->cats[k]);
  }
}

static int count_kind(const fpm_figure *f, enum kind kind)
{
  int n = 0;
  for (int i = 0; i < f->ns; i++)
    n += f->s[i].kind == kind;
  return n;
}

/* Major ticks of a log axis spanning RANGE decades: every decade up to
 * eight of them, then every second, third, …  (0: PLplot's choice.) */
static PLFLT log_tick(int log, double range)
{
  return log && range > 8 ? ceil(range / 8) : 0;
}

/* Everything inside the axes, back to front: bands, grid, data, lines. */
static void draw_content(const fpm_figure *f, const box *b, PLFLT *x, PLFLT *y)
{
  int colour = 0, bars = 0;
  for (int i = 0; i < f->ns; i++)
    if (f->s[i].kind == K_BAND) {
      const series *s = &f->s[i];
      double x0 = fmax(axis_value(s->x[0], f->logx), b->x0);
      double x1 = fmin(axis_value(s->x[1], f->logx), b->x1);
      PLFLT bx[4] = {x0, x1, x1, x0}, by[4] = {b->y0, b->y0, b->y1, b->y1};
      plcol0(C_BAND);
      if (x1 > x0) plfill(4, bx, by);
    }
  /* Bars have no x grid: their x axis holds categories, not numbers. */
  const char *xo = count_kind(f, K_BARS) ? "" : f->logx ? "gl" : "g", *yo = f->logy ? "gl" : "g";
  plcol0(C_GRID);
  plwidth(0.5);
  plbox(xo, log_tick(f->logx, b->x1 - b->x0), 0, yo, log_tick(f->logy, b->y1 - b->y0), 0);
  for (int i = 0; i < f->ns; i++) {
    const series *s = &f->s[i];
    if (s->kind == K_LINE) {
      plcol0(1 + colour++ % C_NDATA);
      pllsty(line_style(s->style));
      plwidth(2.0);
      draw_line(f, s, x, y);
    } else if (s->kind == K_HLINE) {
      double yv = axis_value(s->y[0], f->logy);
      PLFLT hx[2] = {b->x0, b->x1}, hy[2] = {yv, yv};
      plcol0(9);
      pllsty(2);
      plwidth(1.0);
      if (isfinite(yv)) plline(2, hx, hy);
    } else if (s->kind == K_BARS) {
      draw_bars(s, b, bars++, count_kind(f, K_BARS));
    }
  }
  pllsty(1);
  plwidth(1.0);
}

static int has_bars(const fpm_figure *f)
{
  return count_kind(f, K_BARS) > 0;
}

/* The legend: one entry per labelled series, in the colours used above. */
static void draw_legend(const fpm_figure *f)
{
  int n = 0, colour = 0, bars = 0;
  PLINT opt[32], lcol[32], lsty[32], scol[32], snum[32], bcol[32], bpat[32], tcol[32];
  PLFLT lwid[32], ssca[32], bsca[32], bwid[32];
  const char *text[32], *sym[32];
  for (int i = 0; i < f->ns && n < 32; i++) {
    const series *s = &f->s[i];
    int c = s->kind == K_LINE ? 1 + colour++ % C_NDATA
      : s->kind == K_BARS     ? 1 + bars++ % C_NDATA
      : s->kind == K_BAND     ? C_BAND
                              : 9;
    if (!s->label[0]) continue;
    opt[n] = s->kind == K_BAND || s->kind == K_BARS          ? PL_LEGEND_COLOR_BOX
      : s->kind == K_LINE && s->style == FPM_FIG_POINTS      ? PL_LEGEND_SYMBOL
      : s->kind == K_LINE && s->style == FPM_FIG_LINE_POINTS ? PL_LEGEND_LINE | PL_LEGEND_SYMBOL
                                                             : PL_LEGEND_LINE;
    lcol[n] = scol[n] = bcol[n] = c;
    lsty[n] = s->kind == K_HLINE ? 2 : line_style(s->style);
    lwid[n] = s->kind == K_HLINE ? 1.0 : 2.0;
    ssca[n] = bsca[n] = 1.0;
    snum[n] = 1;
    sym[n] = POINT_GLYPH;
    bpat[n] = 0; /* solid fill */
    bwid[n] = 1.0;
    tcol[n] = C_INK;
    text[n++] = s->label;
  }
  if (!n) return;
  PLFLT w, h;
  plcol0(C_INK);
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE, 0.01, 0.01, 0.06, C_BG, C_INK,
           1, 0, 0, n, opt, 1.0, 0.8, 1.8, 0.0, tcol, text, bcol, bpat, bsca, bwid, lcol, lsty,
           lwid, scol, ssca, snum, sym);
}

/* PLplot exits the process (plexit) when PLPLOT_DRV_DIR names a folder
 * without drivers, already in plgDevs: such a folder is refused before
 * PLplot is called. */
static fpm_status check_driver_dir(fpm_error *err)
{
  const char *dir = getenv("PLPLOT_DRV_DIR");
  if (!dir) return FPM_OK;
  char *info = fpm_path_printf("%s/svg.driver_info", dir);
  struct stat sb;
  int ok = info && stat(info, &sb) == 0 && S_ISREG(sb.st_mode);
  free(info);
  if (ok) return FPM_OK;
  return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                       "figure: PLPLOT_DRV_DIR = '%.200s' holds no PLplot svg driver "
                       "(svg.driver_info): unset it, or point it at PLplot's drivers (%s)",
                       dir, FPM_PLPLOT_DRVDIR);
}

static int svg_driver_present(void)
{
  const char *menu_v[128], *devs_v[128], **menu = menu_v, **devs = devs_v;
  int n = 128, found = 0;
  plgDevs(&menu, &devs, &n);
  for (int i = 0; i < n; i++)
    found |= strcmp(devs[i], "svg") == 0;
  return found;
}

static void draw(const fpm_figure *f, int w, int h, FILE *out, PLFLT *x, PLFLT *y)
{
  PLINT stream;
  plmkstrm(&stream);
  plsdev("svg");
  plsfile(out); /* closed by plend1 */
  plscmap0n(16);
  for (int i = 0; i < 16; i++)
    plscol0(i, palette[i][0], palette[i][1], palette[i][2]);
  plspage(0, 0, w, h, 0, 0);
  plinit();
  pladv(0);
  plschr(0.0, 0.9);
  /* Up to 6 digits on the tick labels before PLplot switches to a separate
   * "(x10^n)" label, which is easy to miss. */
  plsxax(6, 0);
  plsyax(6, 0);
  plvpor(0.10, 0.96, has_bars(f) ? 0.18 : 0.13, 0.91);
  box b = data_box(f);
  plwind(b.x0, b.x1, b.y0, b.y1);
  draw_content(f, &b, x, y);
  plcol0(C_INK);
  char xo[16], yo[16];
  snprintf(xo, sizeof xo, "%s", has_bars(f) ? "bc" : f->logx ? "bcnstl" : "bcnst");
  snprintf(yo, sizeof yo, "%s", f->logy ? "bcnstvl" : "bcnstv");
  plbox(xo, log_tick(f->logx, b.x1 - b.x0), 0, yo, log_tick(f->logy, b.y1 - b.y0), 0);
  pllab(has_bars(f) ? "" : f->xlabel, f->ylabel, f->title);
  draw_legend(f);
  plend1();
}

fpm_status fpm_figure_svg(const fpm_figure *f, int w, int h, char **svg, fpm_error *err)
{
  *svg = NULL;
  if (w < 100 || h < 100 || w > 10000 || h > 10000)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "figure: size %d x %d out of range", w, h);
  fpm_status st = check_driver_dir(err);
  if (st != FPM_OK) return st;
  /* Without the driver plinit would prompt on stdin for another device. */
  if (!svg_driver_present())
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "figure: PLplot has no svg driver");
  int nmax = 2;
  for (int i = 0; i < f->ns; i++)
    nmax = f->s[i].n > nmax ? f->s[i].n : nmax;
  PLFLT *x = malloc((size_t)nmax * sizeof *x), *y = malloc((size_t)nmax * sizeof *y);
  char *buf = NULL;
  size_t len = 0;
  FILE *out = x && y ? open_memstream(&buf, &len) : NULL;
  if (!out) {
    free(x);
    free(y);
    return nomem(err);
  }
  draw(f, w, h, out, x, y);
  free(x);
  free(y);
  if (!buf || len == 0) {
    free(buf);
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "figure: PLplot wrote no SVG");
  }
  *svg = buf;
  return FPM_OK;
}
