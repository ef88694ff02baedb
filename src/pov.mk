# src/pov.mk: the POV-Ray exporter, its unit test, the POV-Ray side-by-side
# test (skipped when povray is missing) and the POV-Ray comparison benchmark.
libpenumbra_a_SOURCES += src/pov.h src/pov.c

check_PROGRAMS += tests/pov/export
TESTS += tests/pov/export tests/pov.sh
tests_pov_export_SOURCES = tests/pov/export.c tests/tap.h
tests_pov_export_LDADD = $(PENUMBRA_LIBS)
EXTRA_DIST += tests/pov.sh tests/pov/box.scn tests/pov/sphere.scn tests/pov/camera.scn \
	tests/pov/lights.scn tests/pov/shapes.inc tests/pov/directives.scn tests/pov/functions.scn \
	tests/pov/no-image.scn tests/pov/features.scn bench/pov-compare
