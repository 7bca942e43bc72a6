/* yaml_tree.c — build a position-carrying node tree from libyaml events,
 * and format positions and input text for error messages.
 *
 * The event API is used instead of yaml_parser_load because it lets us
 * reject aliases before they are expanded and keeps every scalar's style,
 * and because it costs no more code than walking the document API.
 */
#include "flexpm/yaml_tree.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <yaml.h>

/* Deeper nesting is never a config; the limit keeps the recursion of
 * build_node bounded on hostile input. */
#define FPM_YMAX_DEPTH 64

typedef struct {
  yaml_parser_t parser;
  fpm_ydoc *doc;
  const char *text;
  size_t len;
  fpm_error *err;
} builder;

/* ---- messages ---------------------------------------------------------- */

char *fpm_yescape(const char *s, size_t len, size_t limit, char *buf, size_t size)
{
  size_t i, o = 0;
  if (size == 0) return buf;
  for (i = 0; i < len; i++) {
    unsigned char c = (unsigned char)s[i];
    size_t need = (c < 0x20 || c == 0x7f) ? 4 : 1;
    /* Keep room for "..." and the NUL; never cut inside a UTF-8 sequence. */
    if (i >= limit || o + need + 4 > size) {
      while (o > 0 && i > 0 && ((unsigned char)s[i] & 0xC0) == 0x80 &&
             ((unsigned char)buf[o - 1] & 0x80)) {
        o--;
        i--;
      }
      memcpy(buf + o, "...", 3);
      o += 3;
      break;
    }
    if (need == 4)
      snprintf(buf + o, 5, "\\x%02X", c);
    else
      buf[o] = (char)c;
    o += need;
  }
  buf[o] = '\0';
  return buf;
}

char *fpm_yloc(const fpm_ynode *node, char *buf, size_t size)
{
  char name[FPM_YESC_LEN];
  const fpm_ydoc *d = node->doc;
  fpm_yescape(d->name, strlen(d->name), FPM_YNAME_MAX, name, sizeof name);
  if (d->has_pos)
    snprintf(buf, size, "%s:%d:%d", name, node->line, node->col);
  else
    snprintf(buf, size, "%s", name);
  return buf;
}

char *fpm_ydescribe(const fpm_ynode *node, char *buf, size_t size)
{
  char v[FPM_YESC_LEN];
  switch (node->kind) {
  case FPM_YSEQ:
    snprintf(buf, size, "a sequence of %zu item%s", node->n, node->n == 1 ? "" : "s");
    break;
  case FPM_YMAP: snprintf(buf, size, "a mapping"); break;
  case FPM_YSCALAR:
    fpm_yescape(node->text, node->len, FPM_YVALUE_MAX, v, sizeof v);
    if (node->style == FPM_YPLAIN && node->len == 0)
      snprintf(buf, size, "an empty value");
    else if (node->style == FPM_YPLAIN)
      snprintf(buf, size, "'%s'", v);
    else if (node->style == FPM_YQUOTED)
      snprintf(buf, size, "'\"%s\"' (a quoted string)", v);
    else
      snprintf(buf, size, "'%s' (a block scalar)", v);
    break;
  }
  return buf;
}

/* Message at a libyaml mark of the document being built. */
static fpm_status mark_error(builder *b, const yaml_mark_t *m, const char *what)
{
  char name[FPM_YESC_LEN];
  fpm_yescape(b->doc->name, strlen(b->doc->name), FPM_YNAME_MAX, name, sizeof name);
  if (b->doc->has_pos)
    return fpm_error_set(b->err, FPM_ERR_CONFIG, -1, 0, "%s:%d:%d: %s", name, (int)m->line + 1,
                         (int)m->column + 1, what);
  return fpm_error_set(b->err, FPM_ERR_CONFIG, -1, 0, "%s: %s", name, what);
}

/* Reader errors (bad UTF-8, control characters) carry a byte offset, not a
 * mark; count lines and characters up to it so they get a position too. */
static yaml_mark_t offset_mark(const builder *b, size_t off)
{
  yaml_mark_t m = {0, 0, 0};
  size_t i;
  for (i = 0; i < off && i < b->len; i++) {
    unsigned char c = (unsigned char)b->text[i];
    if (c == '\n') {
      m.line++;
      m.column = 0;
    } else if ((c & 0xC0) != 0x80) {
      m.column++;
    }
  }
  return m;
}

static fpm_status syntax_error(builder *b)
{
  const yaml_parser_t *p = &b->parser;
  char what[FPM_ERRMSG_LEN];
  yaml_mark_t m;
  if (p->error == YAML_MEMORY_ERROR)
    return fpm_error_set(b->err, FPM_ERR_NOMEM, -1, 0, "%s: out of memory", b->doc->name);
  m = p->error == YAML_READER_ERROR ? offset_mark(b, p->problem_offset) : p->problem_mark;
  if (p->context && p->error != YAML_READER_ERROR && b->doc->has_pos)
    snprintf(what, sizeof what, "YAML syntax error: %s (%s at line %d, column %d)",
             p->problem ? p->problem : "unknown problem", p->context, (int)p->context_mark.line + 1,
             (int)p->context_mark.column + 1);
  else if (p->context && p->error != YAML_READER_ERROR)
    snprintf(what, sizeof what, "YAML syntax error: %s (%s)",
             p->problem ? p->problem : "unknown problem", p->context);
  else
    snprintf(what, sizeof what, "YAML syntax error: %s",
             p->problem ? p->problem : "unknown problem");
  if (p->problem && strstr(p->problem, "cannot start any token") && m.index < b->len &&
      b->text[m.index] == '\t') {
    size_t len = strlen(what);
    snprintf(what + len, sizeof what - len, " (a tab: YAML indents with spaces only)");
  }
  return mark_error(b, &m, what);
}

static fpm_status nomem(builder *b)
{
  return fpm_error_set(b->err, FPM_ERR_NOMEM, -1, 0, "out of memory");
}

/* ---- nodes ------------------------------------------------------------- */

static void node_free(fpm_ynode *n)
{
  size_t i;
  if (!n) return;
  for (i = 0; i < n->n; i++)
    node_free(n->item[i]);
  free(n->item);
  free(n->text);
  free(n);
}

static fpm_ynode *node_new(builder *b, fpm_ykind kind, const yaml_mark_t *m)
{
  fpm_ynode *n = calloc(1, sizeof *n);
  if (!n) return NULL;
  n->kind = kind;
  n->doc = b->doc;
  n->line = (int)m->line + 1;
  n->col = (int)m->column + 1;
  return n;
}

static int node_append(fpm_ynode *parent, fpm_ynode *child)
{
  if (parent->n == parent->cap) {
    size_t cap = parent->cap ? 2 * parent->cap : 8;
    fpm_ynode **it = realloc(parent->item, cap * sizeof *it);
    if (!it) return -1;
    parent->item = it;
    parent->cap = cap;
  }
  parent->item[parent->n++] = child;
  return 0;
}

static fpm_ynode *scalar_new(builder *b, const yaml_mark_t *m, const char *text, size_t len,
                             fpm_ystyle style)
{
  fpm_ynode *n = node_new(b, FPM_YSCALAR, m);
  if (!n) return NULL;
  n->text = malloc(len + 1);
  if (!n->text) {
    free(n);
    return NULL;
  }
  if (len) memcpy(n->text, text, len);
  n->text[len] = '\0';
  n->len = len;
  n->style = style;
  return n;
}

static fpm_status make_scalar(builder *b, const yaml_event_t *ev, fpm_ynode **out)
{
  fpm_ystyle style;
  if (ev->data.scalar.tag) return mark_error(b, &ev->start_mark, "YAML tags are not supported");
  switch (ev->data.scalar.style) {
  case YAML_PLAIN_SCALAR_STYLE: style = FPM_YPLAIN; break;
  case YAML_LITERAL_SCALAR_STYLE:
  case YAML_FOLDED_SCALAR_STYLE: style = FPM_YBLOCK; break;
  default: style = FPM_YQUOTED; break;
  }
  *out = scalar_new(b, &ev->start_mark, (const char *)ev->data.scalar.value, ev->data.scalar.length,
                    style);
  return *out ? FPM_OK : nomem(b);
}

static fpm_status build_node(builder *b, yaml_event_t *ev, int depth, fpm_ynode **out);

/* Children of a sequence or mapping, up to its end event. */
static fpm_status build_children(builder *b, fpm_ynode *n, yaml_event_type_t end, int depth)
{
  for (;;) {
    yaml_event_t ev;
    fpm_ynode *child;
    fpm_status st;
    if (!yaml_parser_parse(&b->parser, &ev)) return syntax_error(b);
    if (ev.type == end) {
      yaml_event_delete(&ev);
      return FPM_OK;
    }
    st = build_node(b, &ev, depth + 1, &child);
    if (st) return st;
    if (node_append(n, child)) {
      node_free(child);
      return nomem(b);
    }
  }
}

static fpm_status build_collection(builder *b, const yaml_event_t *ev, int depth, fpm_ynode **out)
{
  int is_map = ev->type == YAML_MAPPING_START_EVENT;
  const yaml_char_t *tag = is_map ? ev->data.mapping_start.tag : ev->data.sequence_start.tag;
  fpm_ynode *n;
  fpm_status st;
  if (tag) return mark_error(b, &ev->start_mark, "YAML tags are not supported");
  if (depth > FPM_YMAX_DEPTH) return mark_error(b, &ev->start_mark, "nesting too deep");
  n = node_new(b, is_map ? FPM_YMAP : FPM_YSEQ, &ev->start_mark);
  if (!n) return nomem(b);
  st = build_children(b, n, is_map ? YAML_MAPPING_END_EVENT : YAML_SEQUENCE_END_EVENT, depth);
  if (st) {
    node_free(n);
    return st;
  }
  *out = n;
  return FPM_OK;
}

/* Build the node that starts with event EV; consumes (deletes) EV. */
static fpm_status build_node(builder *b, yaml_event_t *ev, int depth, fpm_ynode **out)
{
  fpm_status st;
  *out = NULL;
  switch (ev->type) {
  case YAML_SCALAR_EVENT: st = make_scalar(b, ev, out); break;
  case YAML_SEQUENCE_START_EVENT:
  case YAML_MAPPING_START_EVENT: st = build_collection(b, ev, depth, out); break;
  case YAML_ALIAS_EVENT:
    st = mark_error(b, &ev->start_mark, "YAML aliases are not supported");
    break;
  default: st = mark_error(b, &ev->start_mark, "unexpected YAML event"); break;
  }
  yaml_event_delete(ev);
  return st;
}

/* Expect an event of type T (anything else is a libyaml contract breach). */
static fpm_status expect(builder *b, yaml_event_type_t t, yaml_event_t *ev)
{
  if (!yaml_parser_parse(&b->parser, ev)) return syntax_error(b);
  if (ev->type != t) {
    fpm_status st = mark_error(b, &ev->start_mark, "unexpected YAML event");
    yaml_event_delete(ev);
    return st;
  }
  return FPM_OK;
}

/* The stream: zero or one document. */
static fpm_status build_stream(builder *b)
{
  yaml_event_t ev;
  fpm_status st = expect(b, YAML_STREAM_START_EVENT, &ev);
  if (st) return st;
  yaml_event_delete(&ev);
  if (!yaml_parser_parse(&b->parser, &ev)) return syntax_error(b);
  if (ev.type == YAML_STREAM_END_EVENT) {
    yaml_mark_t m = {0, 0, 0};
    yaml_event_delete(&ev);
    b->doc->root = scalar_new(b, &m, "", 0, FPM_YPLAIN);
    return b->doc->root ? FPM_OK : nomem(b);
  }
  yaml_event_delete(&ev); /* DOCUMENT_START */
  if (!yaml_parser_parse(&b->parser, &ev)) return syntax_error(b);
  if ((st = build_node(b, &ev, 0, &b->doc->root))) return st;
  if ((st = expect(b, YAML_DOCUMENT_END_EVENT, &ev))) return st;
  yaml_event_delete(&ev);
  if (!yaml_parser_parse(&b->parser, &ev)) return syntax_error(b);
  if (ev.type != YAML_STREAM_END_EVENT) {
    st = mark_error(b, &ev.start_mark, "a second YAML document starts here (one is allowed)");
    yaml_event_delete(&ev);
    return st;
  }
  yaml_event_delete(&ev);
  return FPM_OK;
}

fpm_status fpm_ydoc_parse(const char *text, size_t len, const char *name, int has_pos,
                          fpm_ydoc **out, fpm_error *err)
{
  builder b;
  fpm_status st;
  *out = NULL;
  memset(&b, 0, sizeof b);
  b.text = text;
  b.len = len;
  b.err = err;
  b.doc = calloc(1, sizeof *b.doc);
  if (!b.doc || !(b.doc->name = malloc(strlen(name) + 1))) {
    free(b.doc);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  strcpy(b.doc->name, name);
  b.doc->has_pos = has_pos;
  if (!yaml_parser_initialize(&b.parser)) {
    fpm_ydoc_free(b.doc);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  yaml_parser_set_input_string(&b.parser, (const unsigned char *)text, len);
  st = build_stream(&b);
  yaml_parser_delete(&b.parser);
  if (st) {
    fpm_ydoc_free(b.doc);
    return st;
  }
  *out = b.doc;
  return FPM_OK;
}

void fpm_ydoc_free(fpm_ydoc *doc)
{
  if (!doc) return;
  node_free(doc->root);
  free(doc->name);
  free(doc);
}

/* ---- the loaders' arena -------------------------------------------------- */

fpm_status fpm_yarena_keep(fpm_yarena *a, fpm_ydoc *doc, fpm_error *err)
{
  if (a->n == a->cap) {
    size_t cap = a->cap ? 2 * a->cap : 16;
    fpm_ydoc **d = realloc(a->doc, cap * sizeof *d);
    if (!d) {
      fpm_ydoc_free(doc);
      return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    }
    a->doc = d;
    a->cap = cap;
  }
  a->doc[a->n++] = doc;
  return FPM_OK;
}

fpm_status fpm_yarena_parse(fpm_yarena *a, const char *text, size_t len, const char *name,
                            int has_pos, fpm_ydoc **out, fpm_error *err)
{
  fpm_status st = fpm_ydoc_parse(text, len, name, has_pos, out, err);
  if (st == FPM_OK && (st = fpm_yarena_keep(a, *out, err)) != FPM_OK) *out = NULL;
  return st;
}

void fpm_yarena_free(fpm_yarena *a)
{
  for (size_t i = 0; i < a->n; i++)
    fpm_ydoc_free(a->doc[i]);
  free(a->doc);
  a->doc = NULL;
  a->n = a->cap = 0;
}

/* ---- grafting a --set value ------------------------------------------------ */

static fpm_ynode *plain_scalar(const fpm_ydoc *doc, const char *text, size_t len)
{
  fpm_ynode *n = calloc(1, sizeof *n);
  if (!n || !(n->text = malloc(len + 1))) {
    free(n);
    return NULL;
  }
  memcpy(n->text, text, len);
  n->text[len] = '\0';
  n->len = len;
  n->kind = FPM_YSCALAR;
  n->doc = doc;
  n->line = n->col = 1;
  return n;
}

fpm_status fpm_ygraft(fpm_ynode *map, const char *key, size_t len, fpm_ydoc *src, fpm_error *err)
{
  fpm_ynode *empty = plain_scalar(src, "", 0), **slot = NULL, *k = NULL;
  if (!empty) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (!key) {
    slot = len < map->n ? &map->item[len] : NULL;
  } else {
    for (size_t i = 0; i + 1 < map->n && !slot; i += 2)
      if (map->item[i]->kind == FPM_YSCALAR && map->item[i]->len == len &&
          memcmp(map->item[i]->text, key, len) == 0)
        slot = &map->item[i + 1];
  }
  if (!slot && key) {
    if (!(k = plain_scalar(src, key, len)) || node_append(map, k) != 0 ||
        node_append(map, empty) != 0) {
      if (k && map->n && map->item[map->n - 1] == k) map->n--;
      node_free(k);
      node_free(empty);
      return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    }
    slot = &map->item[map->n - 1];
    empty = plain_scalar(src, "", 0); /* the one just placed is replaced below */
    if (!empty) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  if (!slot) {
    node_free(empty);
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_ygraft: no item %zu", len);
  }
  node_free(*slot);
  *slot = src->root;
  src->root = empty;
  return FPM_OK;
}

fpm_ynode *fpm_ymap_ensure(fpm_ynode *map, const char *key, const fpm_ydoc *doc)
{
  size_t len = strlen(key);
  for (size_t i = 0; i + 1 < map->n; i += 2)
    if (map->item[i]->kind == FPM_YSCALAR && map->item[i]->len == len &&
        memcmp(map->item[i]->text, key, len) == 0)
      return map->item[i + 1];
  fpm_ynode *k = plain_scalar(doc, key, len), *v = calloc(1, sizeof *v);
  if (!k || !v || node_append(map, k) != 0) {
    node_free(k);
    free(v);
    return NULL;
  }
  v->kind = FPM_YMAP;
  v->doc = doc;
  v->line = v->col = 1;
  if (node_append(map, v) != 0) {
    map->n--;
    node_free(k);
    free(v);
    return NULL;
  }
  return v;
}
