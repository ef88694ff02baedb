/* stats.c: the --stats summary and the --stats-json report. */
#include <sys/resource.h>

#include "stats.h"

/* Peak resident memory of this process so far, in bytes. */
size_t stats_peak_rss(void)
{
	struct rusage ru;
	if (getrusage(RUSAGE_SELF, &ru) != 0)
		return 0;
	return (size_t)ru.ru_maxrss * 1024u;
}

/* Mean of a sum over a count (0 when the count is 0). */
static double stats_mean(double sum, double count)
{
	return count > 0 ? sum / count : 0.0;
}

/* Prints the human summary. */
void stats_print(const stats_run *run, FILE *f)
{
	const render_stats *r = run->r;
	const exact_stats *e = &r->exact;
	fprintf(f, "penumbra: %s, %dx%d, %d sample(s) per pixel, mode %s, %d thread(s)\n",
		run->scene_path, run->width, run->height, run->aa * run->aa, run->mode, run->threads);
	fprintf(f, "  time: parse %.3f s, bvh %.3f s, render %.3f s (%.3f s of processor time), write %.3f s, total %.3f s\n",
		run->time_parse, r->time_bvh, r->time_render, r->cpu_render, run->time_write, run->time_total);
	fprintf(f, "  memory: peak %.1f MB, bvh %.1f MB\n", run->peak_rss_bytes / 1048576.0, r->bvh_bytes / 1048576.0);
	fprintf(f, "  scene: %zu triangles, %zu lights, %zu bvh nodes\n", run->s->ntris, run->s->nlights, r->bvh_nodes);
	fprintf(f, "  image: %llu tiles, %llu receiver groups, %llu hit points\n", (unsigned long long)r->tiles,
		(unsigned long long)r->groups, (unsigned long long)r->points);
	if (e->groups) {
		fprintf(f, "  exact: %llu (group, light) pairs; occluders per group mean %.1f max %llu; tree nodes mean %.1f max %llu\n",
			(unsigned long long)e->groups, stats_mean((double)e->occluders_sum, (double)e->groups),
			(unsigned long long)e->occluders_max, stats_mean((double)e->nodes_sum, (double)e->groups),
			(unsigned long long)e->nodes_max);
		fprintf(f, "  exact: %llu queries, %.2f visible fragments per query, peak tree memory %.2f MB per thread\n",
			(unsigned long long)e->queries, stats_mean((double)e->fragments, (double)e->queries),
			e->peak_tree_bytes / 1048576.0);
		fprintf(f, "  exact: %.1f inner occluders per group left to %llu segment tests; %llu queries hidden by one convex primitive\n",
			stats_mean((double)e->inner_sum, (double)e->groups), (unsigned long long)e->segment_tests,
			(unsigned long long)e->convex_umbrae);
		fprintf(f, "  exact: culling and clipping %.3f s, queries %.3f s (summed over threads)\n", e->time_cull, e->time_query);
	}
	if (r->stoch.shadow_rays)
		fprintf(f, "  stochastic: %llu shadow rays, %.1f%% occluded, %.3f s tracing (summed over threads)\n",
			(unsigned long long)r->stoch.shadow_rays,
			100.0 * stats_mean((double)r->stoch.occluded, (double)r->stoch.shadow_rays), r->stoch.time_trace);
}

/* Writes the JSON report. */
void stats_print_json(const stats_run *run, FILE *f)
{
	const render_stats *r = run->r;
	const exact_stats *e = &r->exact;
	fprintf(f, "{\n  \"mode\": \"%s\", \"width\": %d, \"height\": %d, \"aa\": %d, \"threads\": %d,\n",
		run->mode, run->width, run->height, run->aa, run->threads);
	fprintf(f, "  \"triangles\": %zu, \"lights\": %zu, \"bvh_nodes\": %zu, \"bvh_bytes\": %zu,\n",
		run->s->ntris, run->s->nlights, r->bvh_nodes, r->bvh_bytes);
	fprintf(f, "  \"time_parse\": %.6f, \"time_bvh\": %.6f, \"time_render\": %.6f, \"cpu_render\": %.6f, \"time_write\": %.6f, \"time_total\": %.6f,\n",
		run->time_parse, r->time_bvh, r->time_render, r->cpu_render, run->time_write, run->time_total);
	fprintf(f, "  \"peak_rss_bytes\": %zu, \"tiles\": %llu, \"groups\": %llu, \"points\": %llu,\n", run->peak_rss_bytes,
		(unsigned long long)r->tiles, (unsigned long long)r->groups, (unsigned long long)r->points);
	fprintf(f, "  \"exact\": {\"groups\": %llu, \"occluders_mean\": %.3f, \"occluders_max\": %llu, \"nodes_mean\": %.3f, "
		"\"nodes_max\": %llu, \"queries\": %llu, \"fragments_per_query\": %.4f, \"peak_tree_bytes\": %llu, "
		"\"inner_mean\": %.3f, \"segment_tests\": %llu, \"convex_umbrae\": %llu, \"time_cull\": %.6f, \"time_query\": %.6f},\n",
		(unsigned long long)e->groups, stats_mean((double)e->occluders_sum, (double)e->groups),
		(unsigned long long)e->occluders_max, stats_mean((double)e->nodes_sum, (double)e->groups),
		(unsigned long long)e->nodes_max, (unsigned long long)e->queries,
		stats_mean((double)e->fragments, (double)e->queries), (unsigned long long)e->peak_tree_bytes,
		stats_mean((double)e->inner_sum, (double)e->groups), (unsigned long long)e->segment_tests,
		(unsigned long long)e->convex_umbrae, e->time_cull, e->time_query);
	fprintf(f, "  \"stochastic\": {\"shadow_rays\": %llu, \"occluded\": %llu, \"time_trace\": %.6f}\n}\n",
		(unsigned long long)r->stoch.shadow_rays, (unsigned long long)r->stoch.occluded, r->stoch.time_trace);
}
