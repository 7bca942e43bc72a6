/* doc.c — the HTML and Markdown twins of a report (doc.h). */
#include "doc.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#include "flexpm/files.h"
#include "flexpm/results.h"

#define FPM_DOC_MAX_FIGURES 32
#define FPM_DOC_MAX_COLS 16

struct fpm_doc {
  FILE *html, *md;
  char *html_text, *md_text;
  size_t html_len, md_len;
  int ncols;
  int in_section;
  int nfig;
  char *fig_name[FPM_DOC_MAX_FIGURES], *fig_svg[FPM_DOC_MAX_FIGURES];
};

/* ---- escaping ----------------------------------------------------------- */

static void html_text(FILE *f, const char *s)
{
  for (; *s; s++) {
    switch (*s) {
    case '<': fputs("&lt;", f); break;
    case '>': fputs("&gt;", f); break;
    case '&': fputs("&amp;", f); break;
    case '"': fputs("&quot;", f); break;
    case '\'': fputs("&#39;", f); break;
    default: fputc(*s, f);
    }
  }
}

/* Markdown: no raw HTML, no emphasis or links by accident, and a cell
 * cannot end at a '|'. */
static void md_text(FILE *f, const char *s, int in_table)
{
  for (; *s; s++) {
    switch (*s) {
    case '<': fputs("&lt;", f); break;
    case '>': fputs("&gt;", f); break;
    case '&': fputs("&amp;", f); break;
    case '\n': fputs(in_table ? " " : "\n", f); break;
    case '|':
    case '\\':
    case '*':
    case '_':
    case '`':
    case '[':
    case ']':
    case '#':
      fputc('\\', f);
      fputc(*s, f);
      break;
    default: fputc(*s, f);
    }
  }
}

/* ---- the document --------------------------------------------------------- */

static const char style[] =
  "body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;color:#222}"
  "h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}"
  "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.3em .6em;"
  "text-align:left}th{background:#f2f2f2}td.num{text-align:right}"
  "figure{margin:1.5em 0}figure svg{width:100%;height:auto;border:1px solid #eee}"
  "figcaption{font-size:.9em;color:#444}pre{background:#f7f7f7;padding:.8em;overflow:auto;"
  "font-size:.8em}.note{border-left:4px solid #d95f02;background:#fff5ec;padding:.5em 1em}";

fpm_status fpm_doc_create(const char *title, fpm_doc **out, fpm_error *err)
{
  fpm_doc *d = calloc(1, sizeof *d);
  if (d) {
    d->html = open_memstream(&d->html_text, &d->html_len);
    d->md = open_memstream(&d->md_text, &d->md_len);
  }
  if (!d || !d->html || !d->md) {
    fpm_doc_free(d);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  }
  fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>", d->html);
  html_text(d->html, title);
  fprintf(d->html, "</title>\n<style>%s</style>\n</head>\n<body>\n<h1>", style);
  html_text(d->html, title);
  fputs("</h1>\n", d->html);
  fputs("# ", d->md);
  md_text(d->md, title, 0);
  fputs("\n", d->md);
  *out = d;
  return FPM_OK;
}

void fpm_doc_free(fpm_doc *d)
{
  if (!d) return;
  if (d->html) fclose(d->html);
  if (d->md) fclose(d->md);
  free(d->html_text);
  free(d->md_text);
  for (int k = 0; k < d->nfig; k++) {
    free(d->fig_name[k]);
    free(d->fig_svg[k]);
  }
  free(d);
}

void fpm_doc_section(fpm_doc *d, const char *id, const char *heading)
{
  if (d->in_section) fputs("</section>\n", d->html);
  d->in_section = 1;
  fprintf(d->html, "<section id=\"%s\">\n<h2>", id);
  html_text(d->html, heading);
  fputs("</h2>\n", d->html);
  fputs("\n## ", d->md);
  md_text(d->md, heading, 0);
  fputs("\n\n", d->md);
}

void fpm_doc_subsection(fpm_doc *d, const char *heading)
{
  fputs("<h3>", d->html);
  html_text(d->html, heading);
  fputs("</h3>\n", d->html);
  fputs("\n### ", d->md);
  md_text(d->md, heading, 0);
  fputs("\n\n", d->md);
}

static void para(fpm_doc *d, int note, const char *fmt, va_list ap)
{
  char buf[4096];
  vsnprintf(buf, sizeof buf, fmt, ap);
  fputs(note ? "<p class=\"note\">" : "<p>", d->html);
  html_text(d->html, buf);
  fputs("</p>\n", d->html);
  if (note) fputs("> ", d->md);
  md_text(d->md, buf, 0);
  fputs("\n\n", d->md);
}

void fpm_doc_para(fpm_doc *d, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  para(d, 0, fmt, ap);
  va_end(ap);
}

void fpm_doc_note(fpm_doc *d, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  para(d, 1, fmt, ap);
  va_end(ap);
}

/* ---- tables ----------------------------------------------------------------- */

static int numeric(const char *s)
{
  char *end;
  if (!*s) return 0;
  strtod(s, &end);
  return end != s && (*end == '\0' || *end == ' ' || *end == '%');
}

void fpm_doc_table(fpm_doc *d, int ncols, const char *const *header)
{
  d->ncols = ncols < FPM_DOC_MAX_COLS ? ncols : FPM_DOC_MAX_COLS;
  fputs("<table>\n<tr>", d->html);
  fputs("|", d->md);
  for (int c = 0; c < d->ncols; c++) {
    fputs("<th>", d->html);
    html_text(d->html, header[c]);
    fputs("</th>", d->html);
    fputc(' ', d->md);
    md_text(d->md, header[c], 1);
    fputs(" |", d->md);
  }
  fputs("</tr>\n", d->html);
  fputs("\n|", d->md);
  for (int c = 0; c < d->ncols; c++)
    fputs("---|", d->md);
  fputc('\n', d->md);
}

void fpm_doc_row(fpm_doc *d, const char *const *cells)
{
  fputs("<tr>", d->html);
  fputs("|", d->md);
  for (int c = 0; c < d->ncols; c++) {
    const char *s = cells[c] ? cells[c] : "";
    fputs(numeric(s) ? "<td class=\"num\">" : "<td>", d->html);
    html_text(d->html, s);
    fputs("</td>", d->html);
    fputc(' ', d->md);
    md_text(d->md, s, 1);
    fputs(" |", d->md);
  }
  fputs("</tr>\n", d->html);
  fputc('\n', d->md);
}

void fpm_doc_table_end(fpm_doc *d)
{
  fputs("</table>\n", d->html);
  fputc('\n', d->md);
}

/* ---- figures, details --------------------------------------------------------- */

/* PLplot names its clip path "text-clipping0" in every file; inlined side
 * by side, the first figure's would clip every figure's text.  Give each
 * figure its own (a new malloc'd SVG, or NULL). */
static char *own_ids(const char *svg, const char *name)
{
  static const char key[] = "text-clipping";
  char id[160];
  size_t n = 0, klen = sizeof key - 1;
  int idlen = snprintf(id, sizeof id, "fig-%s-clip", name);
  for (const char *p = strstr(svg, key); p; p = strstr(p + klen, key))
    n++;
  char *out = malloc(strlen(svg) + n * (size_t)idlen + 1), *q = out;
  if (!out) return NULL;
  for (const char *p = svg, *hit;; p = hit + klen) {
    hit = strstr(p, key);
    size_t len = hit ? (size_t)(hit - p) : strlen(p);
    memcpy(q, p, len);
    q += len;
    if (!hit) break;
    memcpy(q, id, (size_t)idlen);
    q += idlen;
  }
  *q = '\0';
  return out;
}

/* The SVG without its XML declaration and DOCTYPE, for inlining. */
static const char *svg_element(const char *svg)
{
  const char *p = strstr(svg, "<svg");
  return p ? p : svg;
}

fpm_status fpm_doc_figure(fpm_doc *d, const char *name, const fpm_figure *f, const char *caption,
                          fpm_error *err)
{
  char *raw = NULL, *svg;
  if (d->nfig >= FPM_DOC_MAX_FIGURES)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "report: more than %d figures",
                         FPM_DOC_MAX_FIGURES);
  fpm_status st = fpm_figure_svg(f, 800, 450, &raw, err);
  if (st) return st;
  /* The same plot twice in one report (two comparisons) gets name_2, … */
  char unique[128];
  snprintf(unique, sizeof unique, "%s", name);
  for (int k = 0, copy = 1; k < d->nfig; k++)
    if (strcmp(d->fig_name[k], unique) == 0) {
      snprintf(unique, sizeof unique, "%s_%d", name, ++copy);
      k = -1;
    }
  svg = own_ids(raw, unique);
  free(raw);
  d->fig_name[d->nfig] = svg ? malloc(strlen(unique) + 1) : NULL;
  if (!d->fig_name[d->nfig]) {
    free(svg);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  }
  strcpy(d->fig_name[d->nfig], unique);
  d->fig_svg[d->nfig++] = svg;
  name = unique;
  fprintf(d->html, "<figure id=\"fig-%s\">\n%s\n<figcaption>", name, svg_element(svg));
  html_text(d->html, caption);
  fputs("</figcaption>\n</figure>\n", d->html);
  fputs("![", d->md);
  md_text(d->md, caption, 1);
  fprintf(d->md, "](figures/%s.svg)\n\n", name);
  return FPM_OK;
}

void fpm_doc_details(fpm_doc *d, const char *summary, const char *text)
{
  fputs("<details>\n<summary>", d->html);
  html_text(d->html, summary);
  fputs("</summary>\n<pre>", d->html);
  html_text(d->html, text);
  fputs("</pre>\n</details>\n", d->html);
  fputs("<details><summary>", d->md);
  md_text(d->md, summary, 1);
  fputs("</summary>\n\n```text\n", d->md);
  /* A fence longer than any run of backticks would be needed for any
   * text; configs hold none, and a stray one is neutralized. */
  for (const char *s = text; *s; s++)
    fputc(*s == '`' ? '\'' : *s, d->md);
  fputs("\n```\n\n</details>\n\n", d->md);
}

/* ---- writing -------------------------------------------------------------------- */

static fpm_status write_all(fpm_doc *d, const char *dir, const char *html_path, fpm_error *err)
{
  fpm_atomic_file *af[FPM_DOC_MAX_FIGURES + 2] = {NULL};
  FILE *fp;
  int n = 0, made_figdir = 0;
  char *figdir = fpm_path_printf("%s/figures", dir);
  fpm_status st =
    figdir ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  if (st == FPM_OK && d->nfig) {
    if (mkdir(figdir, 0777) == 0)
      made_figdir = 1;
    else if (errno != EEXIST)
      st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot create '%s': %s", figdir, strerror(errno));
  }
  for (int k = 0; st == FPM_OK && k < d->nfig; k++) {
    char *name = fpm_path_printf("%s.svg", d->fig_name[k]);
    st = name ? fpm_atomic_open_in(figdir, name, &af[n], &fp, err)
              : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
    free(name);
    if (st == FPM_OK) {
      fputs(d->fig_svg[k], fp);
      n++;
    }
  }
  if (st == FPM_OK && (st = fpm_atomic_open_in(dir, "report.md", &af[n], &fp, err)) == FPM_OK) {
    fwrite(d->md_text, 1, d->md_len, fp);
    n++;
  }
  if (st == FPM_OK &&
      (st = html_path ? fpm_atomic_open(html_path, &af[n], &fp, err)
                      : fpm_atomic_open_in(dir, "report.html", &af[n], &fp, err)) == FPM_OK) {
    fwrite(d->html_text, 1, d->html_len, fp);
    n++;
  }
  if (st == FPM_OK) {
    st = fpm_atomic_commit_all(af, n, err);
  } else {
    for (int k = 0; k < n; k++)
      fpm_atomic_abort(af[k]);
  }
  if (st != FPM_OK && made_figdir) rmdir(figdir); /* nothing of this report stays */
  free(figdir);
  return st;
}

fpm_status fpm_doc_write(fpm_doc *d, const char *dir, const char *html_path, fpm_error *err)
{
  if (d->in_section) fputs("</section>\n", d->html);
  d->in_section = 0;
  fputs("</body>\n</html>\n", d->html);
  if (fflush(d->html) || fflush(d->md))
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  return write_all(d, dir, html_path, err);
}
