# tests/local.mk: the command-line tests.
TESTS += tests/cli.sh
EXTRA_DIST += tests/cli.sh tests/tap.h tests/cli-colors.scn

# The exact mode against itself with another --seed (scenes/conference.scn).
TESTS += tests/seeds.sh
EXTRA_DIST += tests/seeds.sh

# A no_shadow object blocks nothing in the exact mode, segment tests included.
TESTS += tests/no-shadow.sh
EXTRA_DIST += tests/no-shadow.sh tests/data/no-shadow.scn

# A no_image object is not seen, still casts shadows, and with no_shadow is not there.
TESTS += tests/no-image.sh
EXTRA_DIST += tests/no-image.sh tests/data/no-image.scn

# The exact integrator against 16384 stochastic samples on random triangle soups.
check_PROGRAMS += tests/soup
TESTS += tests/soup
tests_soup_SOURCES = tests/soup.c tests/tap.h
tests_soup_LDADD = $(PENUMBRA_LIBS)

# Pixel values of finish emission and shadowless lights, in every mode.
check_PROGRAMS += tests/shading
TESTS += tests/shading
tests_shading_SOURCES = tests/shading.c tests/handscene.h tests/tap.h
tests_shading_LDADD = $(PENUMBRA_LIBS)
