/*
 * tools/common/stats.h - order statistics of timed runs (fxd-bench): the
 * median, percentiles, spread and mean of a set of samples.
 */
#ifndef FXD_TOOL_STATS_H
#define FXD_TOOL_STATS_H

#include <stddef.h>

typedef struct stats_summary {
    double median, p99, min, max, p25, p75, mean, sd; /* in the samples' unit */
} stats_summary;

/** Sort v[n] ascending. */
void stats_sort(double *v, size_t n);

/** Nearest-rank percentile q (0..1) of the sorted v[n] (n >= 1): the
 *  sample of rank ceil(q n), clamped to 1..n. */
double stats_percentile(const double *sorted, size_t n, double q);

/** The summary of t[n] (n >= 1; t is not reordered): nearest-rank median,
 *  p25, p75 and p99, min and max, mean and sample standard deviation (0
 *  for one sample). `scratch` holds n doubles. */
void stats_summarize(const double *t, size_t n, double *scratch, stats_summary *s);

#endif /* FXD_TOOL_STATS_H */
