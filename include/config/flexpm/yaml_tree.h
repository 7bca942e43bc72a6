/* flexpm/yaml_tree.h — a small YAML node tree (mapping / sequence / scalar) with
 * the 1-based line and column of every node, built from libyaml's event
 * API, plus the helpers that format positions and input text for messages.
 *
 * The config layer needs exact positions for every error and strict control
 * over scalar typing, so the tree keeps each scalar's raw text and style and
 * leaves all typing to the schema (study/schema.h).  Aliases and tags are
 * rejected: a config is plain data, and expanding aliases would let a small
 * file grow without bound.
 */
#ifndef FLEXPM_YAML_TREE_H
#define FLEXPM_YAML_TREE_H

#include <stddef.h>

#include "flexpm/status.h"

typedef enum { FPM_YSCALAR, FPM_YSEQ, FPM_YMAP } fpm_ykind;

/* Scalar styles that matter for typing: only plain scalars can be numbers
 * or booleans ("12" in quotes is a string). */
typedef enum { FPM_YPLAIN, FPM_YQUOTED, FPM_YBLOCK } fpm_ystyle;

typedef struct fpm_ydoc fpm_ydoc;
typedef struct fpm_ynode fpm_ynode;

struct fpm_ynode {
  fpm_ykind kind;
  const fpm_ydoc *doc; /* document (file) the node comes from */
  int line, col;       /* 1-based position of the node's first character */
  /* scalar */
  char *text; /* value, NUL-terminated (may hold inner NULs) */
  size_t len; /* bytes in text */
  fpm_ystyle style;
  /* sequence: the items item[0..n-1];
   * mapping: n/2 pairs, key item[2k] (any node kind), value item[2k+1] */
  size_t n, cap;
  fpm_ynode **item;
};

struct fpm_ydoc {
  char *name;      /* file name (or "--set '...'") shown in messages */
  int has_pos;     /* 0: positions are meaningless (a --set value) */
  fpm_ynode *root; /* never NULL after a successful parse */
};

/* Parse TEXT (LEN bytes) as one YAML document.  An empty stream gives an
 * empty plain scalar at 1:1 (YAML's null).  NAME is copied.  On failure
 * returns FPM_ERR_CONFIG (syntax error, alias, tag, several documents) or
 * FPM_ERR_NOMEM with the message in err, and *out is NULL. */
fpm_status fpm_ydoc_parse(const char *text, size_t len, const char *name, int has_pos,
                          fpm_ydoc **out, fpm_error *err);

void fpm_ydoc_free(fpm_ydoc *doc);

/* Graft the root of SRC (a parsed --set value) into the tree of another
 * document: it becomes the value of KEY (LEN bytes) in mapping MAP,
 * replacing the value there, or a new last pair when MAP has no such key;
 * or, with MAP a sequence and KEY NULL, item LEN.  The node moves: MAP's
 * tree owns it from then on (SRC keeps an empty scalar), and it keeps SRC
 * as its document, so that messages about it name the --set.  FPM_ERR_NOMEM
 * is the only failure. */
fpm_status fpm_ygraft(fpm_ynode *map, const char *key, size_t len, fpm_ydoc *src, fpm_error *err);

/* The value of KEY in mapping MAP; when MAP has no such key, a new empty
 * mapping, added as its last pair (its nodes name DOC in messages).  NULL
 * only when out of memory. */
fpm_ynode *fpm_ymap_ensure(fpm_ynode *map, const char *key, const fpm_ydoc *doc);

/* The documents a loader keeps until it is done (a file, its bases, the
 * --set values, the material library): the nodes it holds point into
 * them.  Zero-initialized is empty; one free releases them all. */
typedef struct {
  fpm_ydoc **doc;
  size_t n, cap;
} fpm_yarena;

/* fpm_ydoc_parse, with the document kept in A. */
fpm_status fpm_yarena_parse(fpm_yarena *a, const char *text, size_t len, const char *name,
                            int has_pos, fpm_ydoc **out, fpm_error *err);
/* Keep DOC (parsed elsewhere) in A; on failure (out of memory) DOC is freed. */
fpm_status fpm_yarena_keep(fpm_yarena *a, fpm_ydoc *doc, fpm_error *err);
void fpm_yarena_free(fpm_yarena *a);

/* Copy S (LEN bytes) into BUF for a message: control characters and DEL
 * become \xNN, and text beyond LIMIT bytes (or what fits in BUF) is cut
 * with "...".  Always NUL-terminates; returns buf. */
char *fpm_yescape(const char *s, size_t len, size_t limit, char *buf, size_t size);

/* Values in messages are cut at this many bytes (a message quotes the
 * value, it does not reproduce a long one); file names at FPM_YNAME_MAX. */
#define FPM_YVALUE_MAX 60
#define FPM_YNAME_MAX 240
/* A buffer that holds any escaped value or file name. */
#define FPM_YESC_LEN 1024

/* "FILE:LINE:COL" of a node, or "FILE" when the document has no positions;
 * the file name is escaped.  Returns buf. */
char *fpm_yloc(const fpm_ynode *node, char *buf, size_t size);

/* A short description of a node's value for "got ..." messages:
 * 'text' for a plain scalar, '"text"' (a quoted string) for a quoted one,
 * "a sequence of N items", "a mapping".  Returns buf. */
char *fpm_ydescribe(const fpm_ynode *node, char *buf, size_t size);

#endif
