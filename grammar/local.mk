# grammar/local.mk: the .scn scene language: scanner and parser (flex, bison),
# the token layer, values, objects, the builder, the --check summary, its
# tests, and the shared include files.

# The generated parser (grammar/scn.c, scn.h, by automake's yacc rule) and
# scanner (grammar/scn-lex.c, by the rule below: scn.l and scn.y would both
# give scn.c) are built in the build tree and shipped in the tarball; they
# are not in the repository.
AM_YFLAGS = -d -Wall -o y.tab.c
BUILT_SOURCES += grammar/scn.h grammar/scn-dirs.h
libpenumbra_a_SOURCES += grammar/scn.y grammar/scn-lex.c \
	src/sdl.h src/sdl.c src/sdl_state.h src/sdl_kw.h src/sdl_kw.c \
	src/sdl_lex.h src/sdl_lex.c src/sdl_val.h src/sdl_val.c src/sdl_sym.h src/sdl_sym.c \
	src/sdl_obj.h src/sdl_obj.c src/sdl_arr.h src/sdl_arr.c src/sdl_build.h src/sdl_build.c \
	src/diag.h src/diag.c src/check.h src/check.c
nodist_libpenumbra_a_SOURCES = grammar/scn-dirs.h

# Where the installed include files are searched after the -I directories.
scnincludedir = $(pkgdatadir)/include
dist_scninclude_DATA = scenes/include/colors.inc

grammar/scn-lex.c: grammar/scn.l
	$(AM_V_LEX)mkdir -p grammar && $(LEX) -o $@ $(srcdir)/grammar/scn.l
EXTRA_DIST += grammar/scn.l
MAINTAINERCLEANFILES = grammar/scn-lex.c grammar/scn.c grammar/scn.h

grammar/scn-dirs.h: Makefile
	$(AM_V_GEN)mkdir -p grammar && \
	echo '#define SCN_DATA_DIR "$(scnincludedir)"' > $@-t && mv $@-t $@
CLEANFILES += grammar/scn-dirs.h

# Tests: golden files in tests/scn (ok/NAME.scn -> NAME.out, err/NAME.scn -> NAME.err).
check_PROGRAMS += tests/sdl
TESTS += tests/sdl tests/scn.sh
tests_sdl_SOURCES = tests/sdl.c tests/handscene.h
tests_sdl_LDADD = $(PENUMBRA_LIBS)
EXTRA_DIST += tests/scn.sh tests/scn
