/*
 * scn_set.c: a scenario's `--set PATH=VALUE` overrides, parsed and applied
 * to its libyaml document before the document is read. A missing key is
 * added, an existing scalar replaced, and a list or mapping replaced by one
 * written in YAML's flow form ([4, 6, 4, 1], {k: 5}); a node shared through
 * an alias is copied on write, so that an override changes the path it names
 * and no other; every node an override made is marked with it, so that
 * messages point at the --set argument (scn_loc_of).
 */
#include <stdlib.h>
#include <string.h>

#include "scn_internal.h"

/* --------------------------------------------------------------- overrides */

void scn_free_parts(char **parts, size_t n)
{
    if (!parts) return;
    for (size_t i = 0; i < n; i++)
        free(parts[i]);
    free(parts);
}

cfii_status scn_parse_set(const char *arg, char ***parts, size_t *nparts, char **value,
                          cfii_msg *msg)
{
    cfii_status rc = CFII_EUSAGE;
    char **p = NULL, *val = NULL, *path = NULL;
    size_t n = 0;
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg) {
        cfii_msgf(msg, "--set %s: expected PATH=VALUE, for example controller.tau=0.5", arg);
        goto out;
    }
    rc = CFII_ENOMEM;
    path = malloc((size_t)(eq - arg) + 1);
    val = cfii_strdup(eq + 1);
    if (!path || !val) goto out;
    memcpy(path, arg, (size_t)(eq - arg));
    path[eq - arg] = 0;
    size_t cap = 1;
    for (const char *c = path; *c; c++)
        cap += *c == '.';
    p = calloc(cap, sizeof *p);
    if (!p) goto out;
    for (char *tok = path, *dot;; tok = dot + 1) {
        dot = strchr(tok, '.');
        if (dot) *dot = 0;
        if (!*tok) {
            cfii_msgf(msg, "--set %s: empty component in the path", arg);
            rc = CFII_EUSAGE;
            goto out;
        }
        if (!(p[n++] = cfii_strdup(tok))) goto out;
        if (!dot) break;
    }
    *parts = p;
    *nparts = n;
    *value = val;
    p = NULL;
    val = NULL;
    rc = CFII_OK;
out:
    scn_free_parts(p, n);
    free(val);
    free(path);
    return rc;
}

static int add_scalar(rd *r, const char *v)
{
    return yaml_document_add_scalar(&r->doc, NULL, (yaml_char_t *)v, (int)strlen(v),
                                    YAML_PLAIN_SCALAR_STYLE);
}

/* Copies node id of document from, with everything under it, into r's
 * document; the new node's id, or 0 when out of memory. */
static int copy_node(rd *r, yaml_document_t *from, int id)
{
    yaml_node_t *n = yaml_document_get_node(from, id);
    if (n->type == YAML_SCALAR_NODE)
        return yaml_document_add_scalar(&r->doc, NULL, n->data.scalar.value,
                                        (int)n->data.scalar.length, n->data.scalar.style);
    if (n->type == YAML_SEQUENCE_NODE) {
        int sid = yaml_document_add_sequence(&r->doc, NULL, YAML_FLOW_SEQUENCE_STYLE);
        for (yaml_node_item_t *it = n->data.sequence.items.start;
             sid && it < n->data.sequence.items.top; it++) {
            int c = copy_node(r, from, *it);
            if (!c || !yaml_document_append_sequence_item(&r->doc, sid, c)) return 0;
        }
        return sid;
    }
    int mid = yaml_document_add_mapping(&r->doc, NULL, YAML_FLOW_MAPPING_STYLE);
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; mid && p < n->data.mapping.pairs.top;
         p++) {
        int k = copy_node(r, from, p->key), v = k ? copy_node(r, from, p->value) : 0;
        if (!v || !yaml_document_append_mapping_pair(&r->doc, mid, k, v)) return 0;
    }
    return mid;
}

/* The node of an override's value: a list or a mapping when it is written
 * in YAML's flow form ([4, 6, 4, 1], {k: 5}), else the scalar itself. Its
 * id, or 0 with *rc and the message set. */
static int add_value(rd *r, const char *arg, const char *value, cfii_status *rc)
{
    if (value[0] != '[' && value[0] != '{') {
        int id = add_scalar(r, value);
        if (!id) *rc = CFII_ENOMEM;
        return id;
    }
    size_t dl, dc, len = strlen(value);
    if (scn_too_deep((const unsigned char *)value, len, &dl, &dc)) {
        cfii_msgf(r->msg, "--set %s: nested deeper than %d levels", arg, SCN_MAX_FLOW_DEPTH);
        *rc = CFII_ESCENARIO;
        return 0;
    }
    yaml_parser_t p;
    yaml_document_t d;
    int id = 0;
    if (!yaml_parser_initialize(&p)) {
        *rc = CFII_ENOMEM;
        return 0;
    }
    yaml_parser_set_input_string(&p, (const unsigned char *)value, len);
    if (!yaml_parser_load(&p, &d)) {
        cfii_msgf(r->msg, "--set %s: the value is not a YAML list or mapping: %s at character %zu",
                  arg, p.problem ? p.problem : "malformed", p.problem_mark.index + 1);
        *rc = p.error == YAML_MEMORY_ERROR ? CFII_ENOMEM : CFII_ESCENARIO;
    } else {
        yaml_node_t *root = yaml_document_get_root_node(&d);
        if (root && !(id = copy_node(r, &d, (int)(root - d.nodes.start) + 1))) *rc = CFII_ENOMEM;
        yaml_document_delete(&d);
    }
    yaml_parser_delete(&p);
    return id;
}

/* How many mapping values and sequence items refer to node id: more than one
 * when the node is an anchor's, reached again through an alias. */
static int refs_to(rd *r, int id)
{
    int n = 0;
    for (yaml_node_t *m = r->doc.nodes.start; m < r->doc.nodes.top; m++) {
        if (m->type == YAML_MAPPING_NODE) {
            for (yaml_node_pair_t *p = m->data.mapping.pairs.start; p < m->data.mapping.pairs.top;
                 p++)
                n += p->value == id;
        } else if (m->type == YAML_SEQUENCE_NODE) {
            for (yaml_node_item_t *it = m->data.sequence.items.start;
                 it < m->data.sequence.items.top; it++)
                n += *it == id;
        }
    }
    return n;
}

/* Copy on write: when the mapping or sequence at *slot is shared through an
 * alias, *slot gets a copy of its own (of the node only, its members stay
 * shared until a later step copies them), so that an override changes the
 * path it names and no other. The copy keeps the original's place in the
 * file for messages; its id goes to *copy (0 when nothing was copied). */
static cfii_status unshare(rd *r, int *slot, int *copy)
{
    *copy = 0;
    yaml_node_t *n = scn_node_at(r, *slot);
    if ((n->type != YAML_MAPPING_NODE && n->type != YAML_SEQUENCE_NODE) || refs_to(r, *slot) < 2)
        return CFII_OK;
    int orig = *slot, map = n->type == YAML_MAPPING_NODE;
    int id = map ? yaml_document_add_mapping(&r->doc, NULL, n->data.mapping.style)
                 : yaml_document_add_sequence(&r->doc, NULL, n->data.sequence.style);
    if (!id) return CFII_ENOMEM;
    n = scn_node_at(r, orig); /* adding a node may have moved the array */
    size_t len = map ? scn_map_len(n) : scn_seq_len(n);
    for (size_t i = 0; i < len; i++) {
        n = scn_node_at(r, orig);
        int ok =
            map ? yaml_document_append_mapping_pair(&r->doc, id, n->data.mapping.pairs.start[i].key,
                                                    n->data.mapping.pairs.start[i].value)
                : yaml_document_append_sequence_item(&r->doc, id, n->data.sequence.items.start[i]);
        if (!ok) return CFII_ENOMEM;
    }
    n = scn_node_at(r, orig);
    scn_node_at(r, id)->start_mark = n->start_mark;
    scn_node_at(r, id)->end_mark = n->end_mark;
    *slot = id;
    *copy = id;
    return CFII_OK;
}

/* Applies one override to the document, adding keys that are not there. */
cfii_status scn_apply_set(rd *r, int which, const char *arg)
{
    char **parts = NULL, *value = NULL;
    size_t np = 0;
    int *copies = NULL; /* ids of the nodes unshare copied, at most one per step */
    size_t ncopies = 0;
    /* A scenario is UTF-8 text, as YAML is; so is an override (libyaml
     * would refuse the node, as if out of memory). */
    const char *bad = cfii_utf8_bad(arg);
    if (bad) {
        cfii_msgf(r->msg,
                  "--set %s: not UTF-8 text (byte 0x%02x at byte %zu); a scenario and its "
                  "overrides are UTF-8",
                  arg, (unsigned char)*bad, (size_t)(bad - arg) + 1);
        return CFII_ESCENARIO;
    }
    cfii_status rc = scn_parse_set(arg, &parts, &np, &value, r->msg);
    if (rc) return rc == CFII_EUSAGE ? CFII_ESCENARIO : rc;
    rc = CFII_ENOMEM;
    if (!(copies = calloc(np, sizeof *copies))) goto out;
    rc = CFII_ESCENARIO;
    yaml_node_t *root = yaml_document_get_root_node(&r->doc);
    if (!root) {
        cfii_msgf(r->msg, "--set %s: the scenario is empty", arg);
        goto out;
    }
    int cur = scn_node_id(r, root);
    for (size_t i = 0; i < np; i++) {
        int last = i + 1 == np;
        yaml_node_t *n = scn_node_at(r, cur);
        int *slot = NULL; /* where the id of the next node is stored */
        if (n->type == YAML_MAPPING_NODE) {
            for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top;
                 p++) {
                yaml_node_t *k = scn_node_at(r, p->key);
                if (k->type == YAML_SCALAR_NODE && !strcmp(scn_scalar(k), parts[i]))
                    slot = &p->value;
            }
            if (!slot || (scn_is_null(scn_node_at(r, *slot)) && !last)) {
                /* Missing (or null): add a mapping, or the scalar itself. */
                int kid = add_scalar(r, parts[i]);
                int vid = !kid ? 0
                          : last
                              ? add_value(r, arg, value, &rc)
                              : yaml_document_add_mapping(&r->doc, NULL, YAML_BLOCK_MAPPING_STYLE);
                if (!kid || !vid) {
                    if (!kid || !last) rc = CFII_ENOMEM;
                    goto out;
                }
                if (slot) {
                    *slot = vid;
                } else if (!yaml_document_append_mapping_pair(&r->doc, cur, kid, vid)) {
                    rc = CFII_ENOMEM;
                    goto out;
                }
                cur = vid;
                continue;
            }
        } else if (n->type == YAML_SEQUENCE_NODE) {
            char *end;
            long idx = strtol(parts[i], &end, 10);
            size_t len = scn_seq_len(n);
            if (*end || end == parts[i] || idx < 0 || (size_t)idx >= len) {
                cfii_msgf(r->msg,
                          "--set %s: '%s' is not an index of %s, a list of %zu items (from 0)", arg,
                          parts[i], i ? parts[i - 1] : "the scenario", len);
                goto out;
            }
            slot = &n->data.sequence.items.start[idx];
        } else {
            cfii_msgf(r->msg, "--set %s: '%s' is a scalar, it has no member '%s'", arg,
                      i ? parts[i - 1] : "the scenario", parts[i]);
            goto out;
        }
        if (last) {
            /* Any node is replaced, a scalar by a scalar or a list (c: 8 or
             * c: [4, 6, 4, 1]); the key's reader checks the kind. */
            int vid = add_value(r, arg, value, &rc);
            if (!vid) goto out;
            *slot = vid; /* slots live in the parent's own array, which adding nodes keeps */
            cur = vid;
        } else {
            if ((rc = unshare(r, slot, &copies[ncopies]))) goto out;
            ncopies += copies[ncopies] != 0;
            rc = CFII_ESCENARIO;
            cur = *slot;
        }
    }
    /* Mark every node this override created, but for the copies, which are
     * the file's own nodes. */
    {
        int total = (int)(r->doc.nodes.top - r->doc.nodes.start);
        int *so = realloc(r->set_of, sizeof(int) * (size_t)total);
        if (!so) {
            rc = CFII_ENOMEM;
            goto out;
        }
        for (int i = r->nset_of; i < total; i++)
            so[i] = which + 1;
        for (size_t i = 0; i < ncopies; i++)
            so[copies[i] - 1] = 0;
        r->set_of = so;
        r->nset_of = total;
    }
    rc = CFII_OK;
out:
    free(copies);
    scn_free_parts(parts, np);
    free(value);
    return rc;
}
