/* doc.h — one report written twice as it is built: a self-contained HTML
 * page (figures inlined as SVG, styles inline, nothing fetched) and a
 * Markdown file with the same tables whose figures are SVG files beside
 * it.  Every string is escaped for the format it goes into, so text from a
 * config (names, paths, sources) cannot become markup. */
#ifndef FPM_REPORT_DOC_H
#define FPM_REPORT_DOC_H

#include <stdio.h>

#include "flexpm/status.h"
#include "figure.h"

typedef struct fpm_doc fpm_doc;

fpm_status fpm_doc_create(const char *title, fpm_doc **out, fpm_error *err);
void fpm_doc_free(fpm_doc *d);

void fpm_doc_section(fpm_doc *d, const char *id, const char *heading);
void fpm_doc_subsection(fpm_doc *d, const char *heading);
/* A paragraph of plain text (escaped). */
void fpm_doc_para(fpm_doc *d, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  ;
/* A note that stands out: where our numbers and the paper's disagree. */
void fpm_doc_note(fpm_doc *d, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  ;

/* A table: the header cells, then rows of cells (plain text, escaped). */
void fpm_doc_table(fpm_doc *d, int ncols, const char *const *header);
void fpm_doc_row(fpm_doc *d, const char *const *cells);
void fpm_doc_table_end(fpm_doc *d);

/* A figure: rendered to SVG, inlined in the HTML and kept as
 * figures/NAME.svg for the Markdown. */
fpm_status fpm_doc_figure(fpm_doc *d, const char *name, const fpm_figure *f, const char *caption,
                          fpm_error *err);

/* Preformatted text (a config) folded away under a summary line. */
void fpm_doc_details(fpm_doc *d, const char *summary, const char *text);

/* Write DIR/report.html (or HTML_PATH), DIR/report.md and DIR/figures/,
 * each through a temporary file, all renamed at the end. */
fpm_status fpm_doc_write(fpm_doc *d, const char *dir, const char *html_path, fpm_error *err);

#endif
