/* test_figure.c — the report's figures (src/report/figure.c) and document
 * writer (src/report/doc.c): the SVG follows the data, text cannot become
 * markup, NaN breaks a line, degenerate data still gives a figure, and a
 * written report is complete or absent.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "doc.h" /* src/report, white-box */
#include "figure.h"

/* 1 if WORD occurs in S as a word of its own ("nan" as a number, not in
 * "dominant-baseline"). */
static int has_word(const char *s, const char *word)
{
  size_t n = strlen(word);
  for (const char *p = strstr(s, word); p; p = strstr(p + 1, word)) {
    int before = p > s && ((p[-1] >= 'a' && p[-1] <= 'z') || p[-1] == '-');
    int after = (p[n] >= 'a' && p[n] <= 'z');
    if (!before && !after) return 1;
  }
  return 0;
}

static int count(const char *s, const char *what)
{
  int n = 0;
  for (const char *p = strstr(s, what); p; p = strstr(p + 1, what))
    n++;
  return n;
}

/* A sine figure of n points, amplitude a, rendered. */
static char *sine_svg(double a, int n, const char *label)
{
  double *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
  for (int i = 0; i < n; i++) {
    x[i] = 100.0 * i / (n - 1);
    y[i] = a * sin(x[i] / 10.0);
  }
  fpm_figure *f;
  fpm_error err;
  char *svg = NULL;
  assert_int_equal(fpm_figure_create("title", "t [ms]", "e_x [µm]", &f, &err), FPM_OK);
  assert_int_equal(fpm_figure_add_line(f, label, x, y, n, FPM_FIG_SOLID, &err), FPM_OK);
  assert_int_equal(fpm_figure_svg(f, 800, 450, &svg, &err), FPM_OK);
  fpm_figure_free(f);
  free(x);
  free(y);
  return svg;
}

static void test_svg_follows_data(void **state)
{
  (void)state;
  char *a = sine_svg(1.0, 201, "run"), *b = sine_svg(1.0, 201, "run"),
       *c = sine_svg(1.5, 201, "run");
  assert_non_null(strstr(a, "<svg"));
  assert_non_null(strstr(a, "</svg>"));
  /* The same data draw the same file; other data another one. */
  assert_string_equal(a, b);
  assert_true(strcmp(a, c) != 0);
  free(a);
  free(b);
  free(c);
}

/* Labels come out as character references: '<', '&' and '#' (PLplot's
 * escape character) are text, never markup or an escape sequence. */
static void test_text_is_escaped(void **state)
{
  (void)state;
  char *s = sine_svg(1.0, 11, "<script>alert('x')</script> & #gm");
  assert_null(strstr(s, "<script"));
  assert_null(strstr(s, "alert"));
  /* '<' is &#x3c;, '#' stays a '#' (&#x23;), not the μ of "#gm". */
  assert_non_null(strstr(s, "&#x3c;"));
  assert_non_null(strstr(s, "&#x23;"));
  assert_null(strstr(s, "&#x3bc;"));
  free(s);
}

/* A NaN splits the series into separate polylines. */
static void test_nan_breaks_line(void **state)
{
  (void)state;
  double x[7] = {0, 1, 2, 3, 4, 5, 6}, y[7] = {0, 1, 0, NAN, 1, 0, 1};
  fpm_figure *f, *g;
  fpm_error err;
  char *s1, *s2;
  assert_int_equal(fpm_figure_create("t", "x", "y", &f, &err), FPM_OK);
  assert_int_equal(fpm_figure_create("t", "x", "y", &g, &err), FPM_OK);
  assert_int_equal(fpm_figure_add_line(f, "", x, y, 7, FPM_FIG_SOLID, &err), FPM_OK);
  y[3] = 0.5;
  assert_int_equal(fpm_figure_add_line(g, "", x, y, 7, FPM_FIG_SOLID, &err), FPM_OK);
  assert_int_equal(fpm_figure_svg(f, 400, 300, &s1, &err), FPM_OK);
  assert_int_equal(fpm_figure_svg(g, 400, 300, &s2, &err), FPM_OK);
  assert_int_equal(count(s1, "<polyline"), count(s2, "<polyline") + 1);
  assert_false(has_word(s1, "nan"));
  free(s1);
  free(s2);
  fpm_figure_free(f);
  fpm_figure_free(g);
}

/* No data, one point, a constant, only NaN, log axes with zeros, bars with
 * a failed entry: each still renders an SVG without NaN coordinates. */
static void test_degenerate_data(void **state)
{
  (void)state;
  double x[3] = {1, 2, 3}, k[3] = {5, 5, 5}, z[3] = {0, 1e-3, 10}, nan3[3] = {NAN, NAN, NAN};
  const char *cats[3] = {"aluminium", "steel", "<b>cfrp</b>"};
  double bars[3] = {38.0, NAN, 8.7};
  for (int c = 0; c < 6; c++) {
    fpm_figure *f;
    fpm_error err;
    char *s;
    assert_int_equal(fpm_figure_create("t", "x", "y", &f, &err), FPM_OK);
    if (c == 1)
      assert_int_equal(fpm_figure_add_line(f, "one", x, k, 1, FPM_FIG_POINTS, &err), FPM_OK);
    if (c == 2)
      assert_int_equal(fpm_figure_add_line(f, "flat", x, k, 3, FPM_FIG_LINE_POINTS, &err), FPM_OK);
    if (c == 3)
      assert_int_equal(fpm_figure_add_line(f, "nan", x, nan3, 3, FPM_FIG_DASHED, &err), FPM_OK);
    if (c == 4) {
      fpm_figure_set_log(f, 1, 1);
      assert_int_equal(fpm_figure_add_line(f, "log", z, z, 3, FPM_FIG_DOTTED, &err), FPM_OK);
      assert_int_equal(fpm_figure_add_band(f, 0.5, 2, "band", &err), FPM_OK);
    }
    if (c == 5) assert_int_equal(fpm_figure_add_bars(f, "bars", cats, bars, 3, &err), FPM_OK);
    assert_int_equal(fpm_figure_svg(f, 400, 300, &s, &err), FPM_OK);
    assert_non_null(strstr(s, "</svg>"));
    assert_false(has_word(s, "nan"));
    assert_false(has_word(s, "inf"));
    assert_null(strstr(s, "<b>"));
    free(s);
    fpm_figure_free(f);
  }
  fpm_figure *f;
  fpm_error err;
  char *s = NULL;
  assert_int_equal(fpm_figure_create("t", "x", "y", &f, &err), FPM_OK);
  assert_int_equal(fpm_figure_svg(f, 10, 300, &s, &err), FPM_ERR_ARG);
  assert_null(s);
  fpm_figure_free(f);
}

/* The document: escaped text in both formats, unique figure names, own
 * clip-path ids per inlined figure, files written together. */
static void test_document(void **state)
{
  (void)state;
  char dir[] = "/tmp/fpm_test_doc_XXXXXX", path[256];
  assert_non_null(mkdtemp(dir));
  fpm_doc *d;
  fpm_error err;
  assert_int_equal(fpm_doc_create("a <title> & 'more'", &d, &err), FPM_OK);
  fpm_doc_section(d, "s1", "Section | one");
  fpm_doc_para(d, "text with <script>alert(1)</script> and *stars* and | pipes");
  fpm_doc_table(d, 2, (const char *const[]){"k", "v"});
  fpm_doc_row(d, (const char *const[]){"<i>x</i>", "1 | 2"});
  fpm_doc_table_end(d);
  double x[2] = {0, 1}, y[2] = {0, 1};
  fpm_figure *f;
  assert_int_equal(fpm_figure_create("t", "x", "y", &f, &err), FPM_OK);
  assert_int_equal(fpm_figure_add_line(f, "l", x, y, 2, FPM_FIG_SOLID, &err), FPM_OK);
  assert_int_equal(fpm_doc_figure(d, "fig", f, "caption <1>", &err), FPM_OK);
  assert_int_equal(fpm_doc_figure(d, "fig", f, "again", &err), FPM_OK);
  fpm_figure_free(f);
  fpm_doc_details(d, "source", "name: <script>x</script>\n`code`");
  assert_int_equal(fpm_doc_write(d, dir, NULL, &err), FPM_OK);
  fpm_doc_free(d);

  snprintf(path, sizeof path, "%s/report.html", dir);
  FILE *h = fopen(path, "r");
  assert_non_null(h);
  static char html[1 << 20];
  size_t n = fread(html, 1, sizeof html - 1, h);
  html[n] = '\0';
  fclose(h);
  assert_null(strstr(html, "<script"));
  assert_null(strstr(html, "<i>"));
  assert_non_null(strstr(html, "&lt;script&gt;"));
  assert_int_equal(count(html, "<svg"), 2);
  assert_non_null(strstr(html, "id=\"fig-fig\""));
  assert_non_null(strstr(html, "id=\"fig-fig_2\""));
  assert_non_null(strstr(html, "fig-fig-clip"));
  assert_non_null(strstr(html, "fig-fig_2-clip"));
  assert_null(strstr(html, "text-clipping"));
  assert_null(strstr(html, "<?xml"));
  snprintf(path, sizeof path, "%s/figures/fig_2.svg", dir);
  assert_int_equal(access(path, R_OK), 0);
  snprintf(path, sizeof path, "%s/report.md", dir);
  FILE *m = fopen(path, "r");
  assert_non_null(m);
  n = fread(html, 1, sizeof html - 1, m);
  html[n] = '\0';
  fclose(m);
  /* Config text is shown verbatim in a fenced code block, where Markdown
   * renders it as text; everywhere else it is escaped. */
  assert_int_equal(count(html, "<script"), 1);
  assert_non_null(strstr(html, "```text\nname: <script>x</script>\n'code'\n```"));
  assert_non_null(strstr(html, "text with &lt;script&gt;"));
  assert_non_null(strstr(html, "](figures/fig.svg)"));
  assert_non_null(strstr(html, "1 \\| 2"));

  /* An unwritable directory: an error, and nothing written. */
  char bad[300];
  snprintf(bad, sizeof bad, "%s/missing/deeper", dir);
  assert_int_equal(fpm_doc_create("t", &d, &err), FPM_OK);
  assert_int_not_equal(fpm_doc_write(d, bad, NULL, &err), FPM_OK);
  assert_non_null(strstr(err.msg, "missing"));
  fpm_doc_free(d);
  char cmd[400];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  assert_int_equal(system(cmd), 0);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_svg_follows_data), cmocka_unit_test(test_text_is_escaped),
    cmocka_unit_test(test_nan_breaks_line),  cmocka_unit_test(test_degenerate_data),
    cmocka_unit_test(test_document),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
