/* sdl_kw.h: the keywords of the scene language, POV-Ray's keywords that
 * penumbra does not support (so that using one is a clear error), the
 * directive names, and the words that make sense in each block, for
 * "did you mean" suggestions [kw_]. */
#ifndef PENUMBRA_SDL_KW_H
#define PENUMBRA_SDL_KW_H

#include <stddef.h>

/* A keyword: its token (TK_UNSUPPORTED for POV-Ray's others) and argument
 * (function id for TK_FUNC1/TK_FUNC2, 0/1/2 = false/true/pi for TK_CONST). */
typedef struct kw_entry {
	const char *name;
	int token;
	int arg;
} kw_entry;

/* Directives (the word after '#'). */
typedef enum kw_directive {
	DIR_UNKNOWN, DIR_UNSUPPORTED, DIR_DECLARE, DIR_LOCAL, DIR_INCLUDE, DIR_IF, DIR_IFDEF,
	DIR_IFNDEF, DIR_ELSEIF, DIR_ELSE, DIR_END, DIR_WHILE, DIR_FOR, DIR_DEBUG, DIR_WARNING,
	DIR_ERROR, DIR_VERSION, DIR_UNDEF, DIR_MACRO, DIR_SWITCH, DIR_CASE, DIR_RANGE, DIR_BREAK
} kw_directive;

/* The keyword name[0 .. len): 1 with *out filled, or 0 when it is not one. */
int kw_find(const char *name, size_t len, kw_entry *out);
/* The directive name[0 .. len) (without '#'). */
kw_directive kw_find_directive(const char *name, size_t len);
/* True when name is a directive's name (used without '#'). */
int kw_is_directive_name(const char *name);
/* Every keyword of the language, for suggestions: their names into out[0 ..),
 * at most cap of them (KW_COUNT_MAX holds them all); returns how many. */
#define KW_COUNT_MAX 256
size_t kw_all(const char **out, size_t cap);
/* Every directive name supported; *n gets the count. */
const char *const *kw_directives(size_t *n);
/* The words that may start an item inside the block opened after the keyword
 * token block_tok (0 for the top level), or NULL when unknown; *n gets the count. */
const char *const *kw_block_words(int block_tok, size_t *n);
/* True when the keyword tables are sorted (checked by the tests). */
int kw_tables_sorted(void);

#endif
