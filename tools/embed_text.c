/* embed_text.c — build-time tool: write a text file as a C array of chars,
 * so that flexpm carries a data file (configs/materials.yaml) and works from
 * any directory.  An array initializer, not a string literal: C11 only
 * promises string literals of 4095 characters, and gcc -pedantic warns
 * beyond that.
 *
 * Usage: embed_text NAME INPUT OUTPUT
 * writes `static const unsigned char NAME[] = {...};` with a final NUL, so
 * the text is (const char *)NAME, a C string of sizeof NAME - 1 bytes.
 * Unsigned, because the bytes of UTF-8 text above 0x7f do not fit a signed
 * char initializer without a warning.
 */
#include <stdio.h>

static int embed(const char *name, const char *in_path, FILE *in, FILE *out)
{
  int c, n = 0;
  if (fprintf(out,
              "/* Generated from %s by tools/embed_text.c; do not edit. */\n"
              "static const unsigned char %s[] = {",
              in_path, name) < 0)
    return -1;
  while ((c = fgetc(in)) != EOF)
    if (fprintf(out, "%s0x%02x,", n++ % 12 ? " " : "\n  ", (unsigned)c) < 0) return -1;
  if (ferror(in)) return -1;
  return fprintf(out, "\n  0x00\n};\n") < 0 ? -1 : 0;
}

int main(int argc, char **argv)
{
  FILE *in, *out;
  int bad;
  if (argc != 4) {
    fprintf(stderr, "usage: embed_text NAME INPUT OUTPUT\n");
    return 2;
  }
  if (!(in = fopen(argv[2], "rb"))) {
    perror(argv[2]);
    return 1;
  }
  if (!(out = fopen(argv[3], "w"))) {
    perror(argv[3]);
    fclose(in);
    return 1;
  }
  bad = embed(argv[1], argv[2], in, out);
  fclose(in);
  if (fclose(out) != 0 || bad) {
    fprintf(stderr, "embed_text: cannot write %s\n", argv[3]);
    remove(argv[3]);
    return 1;
  }
  return 0;
}
