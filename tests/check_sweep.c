/* check_sweep.c: sweep expansion (sweep.c): run counts, the overrides of each
 * run, random draws in range and repeatable, stable ids, and shards that
 * cover the sweep without overlap. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/sweep.h"
#include "support.h"

static scn_scenario *load(void)
{
    scn_scenario *s = NULL;
    cfii_msg m;
    ck_assert_int_eq(scn_load(src_path("scenarios/example1.yaml"), NULL, 0, &s, &m), CFII_OK);
    return s;
}

static sw_def *build(scn_scenario *s, const char *const *grid, size_t ng, const char *const *rnd,
                     size_t nr, const char *list, long samples, unsigned long long seed)
{
    scn_axis ax[8];
    cfii_msg m;
    size_t n = 0;
    for (size_t i = 0; i < ng; i++)
        ck_assert_int_eq(sw_parse_grid(grid[i], &ax[n++], &m), CFII_OK);
    for (size_t i = 0; i < nr; i++)
        ck_assert_int_eq(sw_parse_random(rnd[i], 0, &ax[n++], &m), CFII_OK);
    char *base[] = {"time.end=5"};
    sw_def *d = NULL;
    cfii_status rc = sw_build(s, base, 1, ax, n, list, samples, 1, seed, &d, &m);
    ck_assert_msg(rc == CFII_OK, "%s", m.text);
    for (size_t i = 0; i < n; i++) {
        free(ax[i].path);
        for (size_t j = 0; j < ax[i].nvalues; j++)
            free(ax[i].values[j]);
        free(ax[i].values);
    }
    return d;
}

static char *set_of(const sw_def *d, size_t k, const char *path)
{
    char **sets;
    size_t n;
    ck_assert_int_eq(sw_run_sets(d, k, &sets, &n), CFII_OK);
    char *v = NULL;
    size_t lp = strlen(path);
    for (size_t i = 0; i < n; i++)
        if (!strncmp(sets[i], path, lp) && sets[i][lp] == '=') {
            free(v);
            v = cfii_strdup(sets[i] + lp + 1);
        }
    ck_assert_str_eq(sets[0], "time.end=5"); /* the base overrides come first */
    sw_free_sets(sets, n);
    return v;
}

START_TEST(grid_product_in_order)
{
    scn_scenario *s = load();
    const char *g[] = {"controller.defaults.k=4,5,6", "controller.defaults.eps=1.5,2"};
    sw_def *d = build(s, g, 2, NULL, 0, NULL, 0, 0);
    ck_assert_uint_eq(d->nruns, 6);
    const char *k[] = {"4", "4", "5", "5", "6", "6"}, *e[] = {"1.5", "2", "1.5", "2", "1.5", "2"};
    for (size_t r = 0; r < 6; r++) {
        char *vk = set_of(d, r, "controller.defaults.k"),
             *ve = set_of(d, r, "controller.defaults.eps");
        ck_assert_str_eq(vk, k[r]);
        ck_assert_str_eq(ve, e[r]);
        free(vk);
        free(ve);
    }
    char id[32];
    sw_run_id(d, 5, id, sizeof id);
    ck_assert_str_eq(id, "r0005");
    ck_assert_uint_eq(sw_ncolumns(d), 2);
    ck_assert_str_eq(sw_column(d, 1), "controller.defaults.eps");
    sw_free(d);
    scn_free(s);
}
END_TEST

START_TEST(random_draws_repeatable_and_in_range)
{
    scn_scenario *s = load();
    const char *g[] = {"controller.defaults.k=4,5"};
    const char *r[] = {"plant.states.x11.init=0.5:1.5", "controller.defaults.gamma=0.5:8:log"};
    sw_def *a = build(s, g, 1, r, 2, NULL, 25, 7), *b = build(s, g, 1, r, 2, NULL, 25, 7);
    sw_def *c = build(s, g, 1, r, 2, NULL, 25, 8);
    ck_assert_uint_eq(a->nruns, 50);
    ck_assert_str_eq(a->id, b->id);
    ck_assert_str_ne(a->id, c->id);
    double lo = 1e9, hi = -1e9;
    int differ = 0;
    for (size_t k = 0; k < a->nruns; k++) {
        char *x = set_of(a, k, "plant.states.x11.init"), *y = set_of(b, k, "plant.states.x11.init");
        char *gm = set_of(a, k, "controller.defaults.gamma"),
             *z = set_of(c, k, "plant.states.x11.init");
        double v = atof(x), w = atof(gm);
        ck_assert_str_eq(x, y); /* the same draw in every build */
        differ |= strcmp(x, z) != 0;
        ck_assert(v >= 0.5 && v < 1.5);
        ck_assert(w >= 0.5 && w <= 8);
        lo = fmin(lo, w);
        hi = fmax(hi, w);
        free(x), free(y), free(gm), free(z);
    }
    ck_assert(differ);           /* another seed, other draws */
    ck_assert(lo < 1 && hi > 4); /* log-uniform spreads over the decade */
    sw_free(a), sw_free(b), sw_free(c);
    scn_free(s);
}
END_TEST

START_TEST(list_lines_times_grid)
{
    scn_scenario *s = load();
    const char *g[] = {"controller.defaults.eps=1.5,2"};
    sw_def *d = build(s, g, 1, NULL, 0, src_path("tests/data/sweep_list.txt"), 0, 0);
    ck_assert_uint_eq(d->nruns, 4);
    ck_assert_str_eq(sw_column(d, 0), "list");
    char *k = set_of(d, 2, "controller.defaults.k"), *a = set_of(d, 3, "controller.adaptation");
    ck_assert_str_eq(k, "6");
    ck_assert_str_eq(a, "lyapunov");
    free(k), free(a);
    sw_free(d);
    scn_free(s);
}
END_TEST

START_TEST(shards_partition_the_sweep)
{
    scn_scenario *s = load();
    const char *g[] = {"controller.defaults.k=1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17"};
    sw_def *d = build(s, g, 1, NULL, 0, NULL, 0, 0);
    const int ns[] = {1, 2, 3, 4, 5, 7, 17, 20};
    for (size_t t = 0; t < sizeof ns / sizeof *ns; t++) {
        for (size_t k = 0; k < d->nruns; k++) {
            int owners = 0;
            for (int i = 1; i <= ns[t]; i++)
                owners += sw_in_shard(k, i, ns[t]);
            ck_assert_msg(owners == 1, "run %zu in %d of %d shards", k, owners, ns[t]);
        }
    }
    int i, n;
    cfii_msg m;
    ck_assert_int_eq(sw_parse_shard("2/4", &i, &n, &m), CFII_OK);
    ck_assert(i == 2 && n == 4);
    ck_assert_int_eq(sw_parse_shard("0/4", &i, &n, &m), CFII_EUSAGE);
    ck_assert_int_eq(sw_parse_shard("5/4", &i, &n, &m), CFII_EUSAGE);
    ck_assert_int_eq(sw_parse_shard("x", &i, &n, &m), CFII_EUSAGE);
    sw_free(d);
    scn_free(s);
}
END_TEST

START_TEST(bad_axes)
{
    scn_axis a;
    cfii_msg m;
    ck_assert_int_eq(sw_parse_grid("controller.defaults.k=", &a, &m), CFII_EUSAGE);
    ck_assert_int_eq(sw_parse_grid("controller.defaults.k=1,,2", &a, &m), CFII_EUSAGE);
    ck_assert_int_eq(sw_parse_grid("novalue", &a, &m), CFII_EUSAGE);
    ck_assert_int_eq(sw_parse_random("x=2:1", 0, &a, &m), CFII_EUSAGE);
    ck_assert_int_eq(sw_parse_random("x=0:1:log", 0, &a, &m), CFII_EUSAGE);
    ck_assert_int_eq(sw_parse_random("x=a:b", 0, &a, &m), CFII_EUSAGE);
    scn_scenario *s = load();
    sw_def *d = NULL;
    ck_assert_int_eq(sw_build(s, NULL, 0, NULL, 0, NULL, 0, 0, 0, &d, &m), CFII_EUSAGE);
    ck_assert_msg(strstr(m.text, "no runs"), "%s", m.text);
    scn_axis r;
    ck_assert_int_eq(sw_parse_random("controller.defaults.k=1:2", 0, &r, &m), CFII_OK);
    ck_assert_int_eq(sw_build(s, NULL, 0, &r, 1, NULL, 0, 0, 0, &d, &m), CFII_EUSAGE);
    ck_assert_msg(strstr(m.text, "samples"), "%s", m.text);
    free(r.path);
    scn_free(s);
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {grid_product_in_order,
                                  random_draws_repeatable_and_in_range,
                                  list_lines_times_grid,
                                  shards_partition_the_sweep,
                                  bad_axes,
                                  NULL};
    return run_tests("sweep", "expansion", NULL, NULL, 0, tests);
}
