/*
 * stats.c - order statistics of timed runs; see stats.h.
 */
#include "stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void stats_sort(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
}

double stats_percentile(const double *sorted, size_t n, double q)
{
    size_t r = (size_t)ceil(q * (double)n);
    if (r < 1)
        r = 1;
    if (r > n)
        r = n;
    return sorted[r - 1];
}

void stats_summarize(const double *t, size_t n, double *scratch, stats_summary *s)
{
    size_t i;
    double sum = 0, ss = 0;
    memcpy(scratch, t, n * sizeof *t);
    stats_sort(scratch, n);
    s->median = stats_percentile(scratch, n, 0.5);
    s->p99 = stats_percentile(scratch, n, 0.99);
    s->p25 = stats_percentile(scratch, n, 0.25);
    s->p75 = stats_percentile(scratch, n, 0.75);
    s->min = scratch[0];
    s->max = scratch[n - 1];
    for (i = 0; i < n; i++)
        sum += t[i];
    s->mean = sum / (double)n;
    for (i = 0; i < n; i++)
        ss += (t[i] - s->mean) * (t[i] - s->mean);
    s->sd = n > 1 ? sqrt(ss / (double)(n - 1)) : 0.0;
}
