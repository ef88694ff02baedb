/* sdl.c: unit tests of the scene language's parts: keyword tables, the
 * edit distance of suggestions, number literals, and parsing from a buffer. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "diag.h"
#include "sdl.h"
#include "sdl_kw.h"
#include "status.h"
#include "handscene.h"
#include "tap.h"


/* Parses text like hand_parse() and keeps the first line of its messages in msg. */
static int parse_msg(const char *text, scene *s, char *msg, int n)
{
	FILE *sink = tmpfile();
	sdl_opts o = { NULL, 0, sink, true, 0, 0, 0 };
	*s = (scene){ 0 };
	int rc = sdl_load_buffer("test.scn", text, strlen(text), &o, s);
	msg[0] = '\0';
	if (sink) {
		rewind(sink);
		if (!fgets(msg, n, sink))
			msg[0] = '\0';
		fclose(sink);
	}
	msg[strcspn(msg, "\n")] = '\0';
	return rc;
}

/* Line ends of Unix, Windows and classic Mac OS files end comments and count
 * lines alike (POV-Ray reads all three). */
static void test_line_ends(void)
{
	static const char *const ends[] = { "\n", "\r\n", "\r" };
	for (int i = 0; i < 3; i++) {
		char text[256], msg[256];
		snprintf(text, sizeof text, "// a comment%ssphere { 0, 1 }%s%sbox { 0, 1 }%s", ends[i], ends[i], ends[i],
			 ends[i]);
		scene s;
		int rc = parse_msg(text, &s, msg, sizeof msg);
		tap_ok(rc == PN_EXIT_OK && s.nobjects == 2, "line ends %d: the comment ends at its line end (%zu objects)",
		       i, s.nobjects);
		scene_free(&s);
		snprintf(text, sizeof text, "sphere { 0, 1 }%s%sbox { 0, Q }%s", ends[i], ends[i], ends[i]);
		rc = parse_msg(text, &s, msg, sizeof msg);
		tap_ok(rc == PN_EXIT_SCENE && strncmp(msg, "test.scn:3:10: error: undeclared identifier 'Q'", 47) == 0,
		       "line ends %d: an error on line 3 is reported there (%s)", i, msg);
		scene_free(&s);
	}
}

/* The keyword tables are sorted, so that binary search finds every word. */
static void test_tables(void)
{
	tap_ok(kw_tables_sorted(), "keyword tables are sorted");
	kw_entry k;
	tap_ok(kw_find("look_at", 7, &k) && strcmp(k.name, "look_at") == 0, "look_at is a keyword");
	tap_ok(kw_find("phong", 5, &k) && strcmp(k.name, "phong") == 0, "phong is a known POV-Ray keyword");
	tap_ok(!kw_find("look", 4, &k), "look is not a keyword");
	tap_ok(kw_find_directive("declare", 7) == DIR_DECLARE, "declare is a directive");
	tap_ok(kw_find_directive("macro", 5) == DIR_MACRO, "macro is a directive");
	tap_ok(kw_find_directive("switch", 6) == DIR_SWITCH && kw_find_directive("break", 5) == DIR_BREAK,
	       "switch and break are directives");
	tap_ok(kw_find_directive("fopen", 5) == DIR_UNSUPPORTED, "fopen is an unsupported directive");
}

/* Suggestions: the edit distance and the closest candidate. */
static void test_distance(void)
{
	tap_ok(diag_distance("look_a", "look_at", 2) == 2, "one insertion costs 2 half points");
	tap_ok(diag_distance("Sphere", "sphere", 2) == 1, "a change of case costs 1 half point");
	tap_ok(diag_distance("lokoat", "lookat", 2) == 2, "a transposition costs 2 half points");
	const char *c[] = { "location", "look_at", "angle" };
	tap_ok(diag_closest("look_a", c, 3) && strcmp(diag_closest("look_a", c, 3), "look_at") == 0,
	   "look_a suggests look_at");
	tap_ok(diag_closest("xyzzy", c, 3) == NULL, "no suggestion for an unrelated word");
}

/* Number literals, through a declared value used as a sphere radius. */
static void test_numbers(void)
{
	static const struct { const char *text; double want; } cases[] = {
		{ "1", 1 }, { ".5", 0.5 }, { "2e-3", 2e-3 }, { "1.25E2", 125 }, { "0.1", 0.1 },
		{ "123456789012345678", 123456789012345678.0 }, { "1e-30", 1e-30 }, { "3.", 3 },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char text[200];
		snprintf(text, sizeof text, "light_source { <%s, 0, 0> color rgb 1 }", cases[i].text);
		scene s;
		int rc = hand_parse(text, &s);
		tap_ok(rc == PN_EXIT_OK && s.nlights == 1 && s.lights[0].centre.x == cases[i].want,
		   "literal %s reads as %.17g", cases[i].text, cases[i].want);
		scene_free(&s);
	}
	scene s;
	tap_ok(hand_parse("light_source { <1e400, 0, 0> color rgb 1 }", &s) == PN_EXIT_SCENE, "1e400 is an error");
}

/* Bad input of every kind gives an error code, never a crash. */
static void test_bad_input(void)
{
	static const char *const bad[] = { "", "{", "}", "sphere {", "\"", "/*", "#if (1)", "#end",
		"#declare", "#declare A =", "<1,2>", "#while (1) #end", "\x01\x02\xff", "((((((",
		"mesh2 { vertex_vectors { 1e12, <0,0,0> } }", "#include \"\"", "object { A }" };
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		scene s;
		int rc = hand_parse(bad[i], &s);
		tap_ok(rc == PN_EXIT_SCENE || rc == PN_EXIT_RESOURCE || rc == PN_EXIT_INPUT || (i == 0 && rc == PN_EXIT_OK),
		   "bad input %zu gives exit code %d", i, rc);
		tap_ok(s.ntris == 0 && s.tris == NULL, "and leaves the scene empty");
	}
}

/* Macros: objects made in a loop, values returned, parameters by value and
 * by reference, and the arity error at the call. */
static void test_macros(void)
{
	scene s;
	char msg[256];
	int rc = hand_parse("#macro Row(N) #for (I, 0, N - 1) box { <2 * I, 0, 0>, <2 * I + 1, 1, 1> } #end #end\n"
		       "union { Row(10) }", &s);
	tap_ok(rc == PN_EXIT_OK && s.ntris == 120, "a macro makes 10 boxes in a loop (%zu triangles)", s.ntris);
	scene_free(&s);
	rc = hand_parse("#macro Sq(X) X * X #end\n#macro Set(V, X) #declare V = Sq(X); #end\n"
		   "#declare A = 0; Set(A, 3)\nlight_source { <A, Sq(A + 1), 0> color rgb 1 }", &s);
	tap_ok(rc == PN_EXIT_OK && s.nlights == 1 && s.lights[0].centre.x == 9 && s.lights[0].centre.y == 100,
	       "a macro's value, and a parameter set by reference");
	scene_free(&s);
	rc = hand_parse("#declare O = sphere { 0, 1 }\n#macro Put(T, D) object { T translate D } #end\n"
		   "union { #for (I, 0, 99) Put(O, I * x) #end }", &s);
	tap_ok(rc == PN_EXIT_OK && s.nobjects == 1 && s.ntris == 72000, "an object passed to 100 calls (%zu triangles)",
	       s.ntris);
	scene_free(&s);
	rc = parse_msg("#macro B(R) sphere { 0, R } #end\nB(1, 2)", &s, msg, sizeof msg);
	tap_ok(rc == PN_EXIT_SCENE && strcmp(msg, "test.scn:2:1: error: the macro 'B' takes 1 argument, not 2") == 0,
	       "a call with too many arguments is an error at the call (%s)", msg);
	scene_free(&s);
}

/* Arrays: values indexed in a loop, objects in an array, and an index out
 * of range reported at the index. */
static void test_arrays(void)
{
	scene s;
	char msg[256];
	int rc = hand_parse("#declare P = array[2][2] { { <0, 0, 0>, <3, 0, 0> }, { <0, 3, 0>, <3, 3, 0> } }\n"
		       "#declare O = array[2] { sphere { 0, 1 }, box { -1, 1 } }\n"
		       "union { #for (I, 0, 1) #for (J, 0, 1) object { O[J] translate P[I][J] } #end #end }", &s);
	tap_ok(rc == PN_EXIT_OK && s.ntris == 2 * 720 + 2 * 12, "objects of an array placed from another (%zu triangles)",
	       s.ntris);
	scene_free(&s);
	rc = hand_parse("#declare A = array[4];\n#for (I, 0, 3) #declare A[I] = I * I; #end\n"
		   "light_source { <A[3], dimension_size(A, 1), dimensions(A)> color rgb 1 }", &s);
	tap_ok(rc == PN_EXIT_OK && s.nlights == 1 && s.lights[0].centre.x == 9 && s.lights[0].centre.y == 4
	       && s.lights[0].centre.z == 1, "elements set in a loop, and the array's sizes");
	scene_free(&s);
	rc = parse_msg("#declare A = array[2] { 1, 2 }\nsphere { 0, A[2] }", &s, msg, sizeof msg);
	tap_ok(rc == PN_EXIT_SCENE && strncmp(msg, "test.scn:2:15: error: index 2 is out of the range of 'A'", 56) == 0,
	       "an index out of range is an error at the index (%s)", msg);
	scene_free(&s);
}

/* #switch: the clause that holds and the ones after it up to #break, as
 * POV-Ray reads them; #break out of a #while whose condition is a constant. */
static void test_switch(void)
{
	scene s;
	int rc = hand_parse("#declare F = 0;\n#switch (2) #case (1) #declare F = F + 1; #case (2) #declare F = F + 10;\n"
		       "#case (3) #declare F = F + 100; #break #else #declare F = F + 1000; #end\n"
		       "#declare N = 0; #while (1) #declare N = N + 1; #if (N = 4) #break #end #end\n"
		       "light_source { <F, N, 0> color rgb 1 }", &s);
	tap_ok(rc == PN_EXIT_OK && s.nlights == 1 && s.lights[0].centre.x == 110 && s.lights[0].centre.y == 4,
	       "a #switch falls through to its #break, and #break ends a #while");
	scene_free(&s);
}

/* Entry point. */
int main(void)
{
	test_tables();
	test_distance();
	test_numbers();
	test_bad_input();
	test_line_ends();
	test_macros();
	test_arrays();
	test_switch();
	return tap_done();
}
