# src/exact.mk: convex polygons, Plücker lines, the shaft, the lazy BSP, the
# closed convex primitives and the exact soft-shadow integrator, with their
# unit tests.
libpenumbra_a_SOURCES += src/polygon.h src/polygon.c src/plucker.h src/shaft.h src/shaft.c src/topo.h src/topo.c \
	src/lazyvis.h src/lazyvis.c src/convex.h src/convex.c src/exact.h src/exact.c

check_PROGRAMS += tests/polygon tests/exact tests/convex tests/topo
TESTS += tests/polygon tests/exact tests/convex tests/topo
tests_polygon_SOURCES = tests/polygon.c tests/tap.h
tests_polygon_LDADD = $(PENUMBRA_LIBS)
tests_exact_SOURCES = tests/exact.c tests/handscene.h tests/tap.h
tests_exact_LDADD = $(PENUMBRA_LIBS)
tests_convex_SOURCES = tests/convex.c tests/handscene.h tests/tap.h
tests_convex_LDADD = $(PENUMBRA_LIBS)
tests_topo_SOURCES = tests/topo.c tests/handscene.h tests/tap.h
tests_topo_LDADD = $(PENUMBRA_LIBS)
