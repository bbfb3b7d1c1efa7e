/* fuzz_scenario.c: libFuzzer target for the scenario loader and the
 * compilation of its expressions (scn_load_buffer, cl_build, out_select). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "cfii/closedloop.h"
#include "cfii/output.h"
#include "cfii/scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    cfii_msg msg;
    if (scn_load_buffer("fuzz.yaml", data, size, NULL, 0, &s, &msg) == CFII_OK &&
        cl_build(s, &m, &msg) == CFII_OK) {
        size_t *idx = NULL, n = 0;
        if (out_select(m, s, &idx, &n, &msg) == CFII_OK) free(idx);
        /* One evaluation of the initial state and the right-hand side. */
        double *y = calloc(cl_size(m) + 1, sizeof *y), *yd = calloc(cl_size(m) + 1, sizeof *yd);
        if (y && yd && cl_initial(m, y, &msg) == CFII_OK) (void)cl_rhs(m, s->t0, y, yd);
        free(y);
        free(yd);
    }
    cl_free(m);
    scn_free(s);
    return 0;
}
