# Build-time tools, run by the build and not installed.
# embed_text: a data file as a C array (the material library, src/study/).
embed_text = executable('embed_text', 'embed_text.c', native: true)
