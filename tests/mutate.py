#!/usr/bin/env python3
"""Mutation testing: does the test suite fail when the code is wrong?

Each mutation below is one small change to src/ (a term dropped, a sign
flipped, a factor of 1.1, an index off by one, a validation removed, a
resume or atomicity rule broken). For each, in a copy of the source tree
under WORKDIR (default /tmp/cfii-mutate), the change is made, cfii is
rebuilt, and the tests run one at a time, fastest killers first, until one
fails: the mutation is "killed" by that test, or it "survived" every test.
The kill rate and the survivors go into docs/testing.md, between the
markers of its section "Mutation testing".

Not run by CI (about ten minutes on two cores): run it before resolving
a change to the model or the integrator.

    tests/mutate.py [--only ID,ID...] [--list] [--workdir DIR] [--no-write]
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

ROOT = os.environ.get("CFII_ROOT") or os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The tests, in the order they are tried (ctest names). valgrind, slurm,
# plots and install are left out: slow, and about memory, the scheduler,
# figures and packaging rather than results.
TESTS = ["reference", "controller", "closedloop", "example1", "paper", "scenario", "expr",
         "sweep", "cli", "sweep_cli", "outputs", "metrics", "schedulers", "bounds", "chain",
         "values", "huge", "nomem", "numfmt"]

# (id, category, file, old text, new text, what). The old text must occur
# exactly once in the file.
M = [
    # --- the controller's equations (docs/model.md section 3) ---
    ("S-zprev", "equation", "src/controller.c",
     "const double S = -zprev - c->k * zf[i] + zf[i + 1];",
     "const double S = -c->k * zf[i] + zf[i + 1];",
     "S_i without -zf_{i-1}"),
    ("S-next-sign", "equation", "src/controller.c",
     "const double S = -zprev - c->k * zf[i] + zf[i + 1];",
     "const double S = -zprev - c->k * zf[i] - zf[i + 1];",
     "S_i with -zf_{i+1}"),
    ("S-k", "equation", "src/controller.c",
     "const double S = -zprev - c->k * zf[i] + zf[i + 1];",
     "const double S = -zprev - 1.1 * c->k * zf[i] + zf[i + 1];",
     "S_i with 1.1 k_i"),
    ("beta-1.1", "equation", "src/controller.c",
     "const double beta = c->gamma * pf * q;",
     "const double beta = 1.1 * c->gamma * pf * q;",
     "beta_i scaled by 1.1"),
    ("thhat-pfd", "equation", "src/controller.c",
     "thd[qo + k] = -c->gamma * pf * S - c->gamma * pfd * q - c->gamma * c->sigma * est;",
     "thd[qo + k] = -c->gamma * pf * S - c->gamma * c->sigma * est;",
     "I&I thhat' without -gamma phif' zf"),
    ("thhat-sigma-sign", "equation", "src/controller.c",
     "thd[qo + k] = -c->gamma * pf * S - c->gamma * pfd * q - c->gamma * c->sigma * est;",
     "thd[qo + k] = -c->gamma * pf * S - c->gamma * pfd * q + c->gamma * c->sigma * est;",
     "I&I leakage with the wrong sign"),
    ("thhat-S-1.1", "equation", "src/controller.c",
     "thd[qo + k] = -c->gamma * pf * S - c->gamma * pfd * q - c->gamma * c->sigma * est;",
     "thd[qo + k] = -1.1 * c->gamma * pf * S - c->gamma * pfd * q - c->gamma * c->sigma * est;",
     "I&I thhat' with 1.1 gamma phif S"),
    ("estd-qd", "equation", "src/controller.c",
     "estd = thd[qo + k] + c->gamma * (pfd * q + pf * qd);",
     "estd = thd[qo + k] + c->gamma * (pfd * q);",
     "beta' without phif zf'"),
    ("lyap-q", "equation", "src/controller.c",
     "thd[qo + k] = c->gamma * pf * zf[i] - c->gamma * c->sigma * est;",
     "thd[qo + k] = c->gamma * pf * q - c->gamma * c->sigma * est;",
     "Lyapunov law on p_j instead of zf_n (matters with M)"),
    ("lyap-sigma", "equation", "src/controller.c",
     "thd[qo + k] = c->gamma * pf * zf[i] - c->gamma * c->sigma * est;",
     "thd[qo + k] = c->gamma * pf * zf[i];",
     "Lyapunov law without leakage"),
    ("obs-Gamma-1.1", "equation", "src/controller.c",
     "w->eta[a] = etahf[ro + a] + c->Gamma[a] * q;",
     "w->eta[a] = etahf[ro + a] + 1.1 * c->Gamma[a] * q;",
     "observer eta = etahf + 1.1 Gamma zf"),
    ("obs-S-sign", "equation", "src/controller.c",
     "ethd[ro + a] = acc - c->Gamma[a] * S;",
     "ethd[ro + a] = acc + c->Gamma[a] * S;",
     "observer etahf' with +Gamma S"),
    ("dhatd-qd", "equation", "src/controller.c",
     "dhatd += c->C[a] * (ethd[ro + a] + c->Gamma[a] * qd);",
     "dhatd += c->C[a] * ethd[ro + a];",
     "dhat' without C Gamma zf'"),
    ("abf-zprev", "equation", "src/controller.c",
     "const double abf = -zprev - c->k * zf[i] - estphi - dhat;",
     "const double abf = -c->k * zf[i] - estphi - dhat;",
     "alpha-bar-f without -zf_{i-1}"),
    ("abfd-zdprev", "equation", "src/controller.c",
     "const double abfd = -zdprev - c->k * zfd[i] - rate - dhatd;",
     "const double abfd = 0 * zdprev - c->k * zfd[i] - rate - dhatd;",
     "alpha-bar-f' without -zf_{i-1}'"),
    ("abfd-dhatd", "equation", "src/controller.c",
     "const double abfd = -zdprev - c->k * zfd[i] - rate - dhatd;",
     "const double abfd = -zdprev - c->k * zfd[i] - rate;",
     "alpha-bar-f' without -dhat'"),
    ("abar-tau", "equation", "src/controller.c",
     "const double abar = s->tau * abfd + abf;",
     "const double abar = s->tau_a * abfd + abf;",
     "inverse filter with tau_alpha instead of tau"),
    ("ff-1.1", "equation", "src/controller.c",
     "const double prev_rate = i ? w->afd[i - 1] : in->yr_dot;",
     "const double prev_rate = i ? 1.1 * w->afd[i - 1] : in->yr_dot;",
     "feed-forward af'_{i-1} scaled by 1.1"),
    ("ff-yrdot", "equation", "src/controller.c",
     "const double prev_rate = i ? w->afd[i - 1] : in->yr_dot;",
     "const double prev_rate = i ? w->afd[i - 1] : 0;",
     "alpha_1 without yr'"),
    ("ex-eps", "equation", "src/controller.c",
     "const double ex = s->epsp[i + 1] * s->c[i] * xi[0];",
     "const double ex = s->epsp[i] * s->c[i] * xi[0];",
     "eps^i c_i xi_1 written eps^(i-1)"),
    ("alpha-f-sign", "equation", "src/controller.c",
     "w->alpha[i] = abar - ex - in->f[i] + prev_rate;",
     "w->alpha[i] = abar - ex + in->f[i] + prev_rate;",
     "alpha_i with +f_i"),
    ("afd-tau", "equation", "src/controller.c",
     "w->afd[i] = (w->alpha[i] - af[i]) / s->tau_a;",
     "w->afd[i] = (w->alpha[i] - af[i]) / s->tau;",
     "virtual-control filter with tau"),
    ("xi-eps-middle", "equation", "src/controller.c",
     "xid[i] = -s->epsp[i + 1] * s->c[i] * xi[0] + ((xi[i + 1] + af[i]) - w->alpha[i]);",
     "xid[i] = -s->epsp[i] * s->c[i] * xi[0] + ((xi[i + 1] + af[i]) - w->alpha[i]);",
     "auxiliary rows with eps^(i-1)"),
    ("xi-filter-sign", "equation", "src/controller.c",
     "xid[i] = -s->epsp[i + 1] * s->c[i] * xi[0] + ((xi[i + 1] + af[i]) - w->alpha[i]);",
     "xid[i] = -s->epsp[i + 1] * s->c[i] * xi[0] + ((xi[i + 1] - af[i]) + w->alpha[i]);",
     "auxiliary rows with alpha - af"),
    ("xi-last", "equation", "src/controller.c",
     "xid[n] = -s->epsp[n + 1] * s->c[n] * xi[0];",
     "xid[n] = -s->epsp[n] * s->c[n] * xi[0];",
     "xi_{n+1}' with eps^n"),
    ("wbar-chi-h", "equation", "src/controller.c",
     "return s->k_last * z - chi * s->h * v + w->wbar_rest;",
     "return s->k_last * z + chi * s->h * v + w->wbar_rest;",
     "wbar with +chi h v"),
    ("wbar-rest-xi", "equation", "src/controller.c",
     "return -afd_n + s->epsp[s->n + 1] * s->c[s->n] * y[s->L.xi];",
     "return -afd_n + s->epsp[s->n] * s->c[s->n] * y[s->L.xi];",
     "wbar's eps^(n+1) c_{n+1} xi_1 with eps^n"),
    ("w-vartheta", "equation", "src/controller.c",
     "return -a * az / sqrt(az * az + s->vartheta * s->vartheta);",
     "return -a * az / sqrt(az * az + s->vartheta);",
     "bounding law with vartheta instead of vartheta^2"),
    ("chihat-leak", "equation", "src/controller.c",
     "return s->last_step == CTL_NUSSBAUM ? 0 : -(s->psi * s->Psi);",
     "return s->last_step == CTL_NUSSBAUM ? 0 : -(s->Psi);",
     "chihat' leakage -Psi chihat instead of -psi Psi chihat"),
    ("nussbaum-cos", "equation", "src/controller.c",
     "if (s->last_step == CTL_NUSSBAUM) return chihat * chihat * cos(chihat) * wbar;",
     "if (s->last_step == CTL_NUSSBAUM) return chihat * chihat * sin(chihat) * wbar;",
     "Nussbaum N(X) = X^2 sin X"),
    ("v-h", "equation", "src/controller.c",
     "ydot[L->v] = -s->h * v + w->w;",
     "ydot[L->v] = -1.1 * s->h * v + w->w;",
     "actuator filter v' = -1.1 h v + w"),
    ("zf-tau", "equation", "src/controller.c",
     "w->zfd[i] = (w->z[i] - zf[i]) / s->tau;",
     "w->zfd[i] = 1.1 * (w->z[i] - zf[i]) / s->tau;",
     "error filter 10 % fast"),
    ("phif-tau", "equation", "src/controller.c",
     "w->phifd[k] = (in->phi[k] - phif[k]) / s->tau;",
     "w->phifd[k] = (in->phi[k] - phif[k]) / s->tau_a;",
     "regressor filter with tau_alpha"),
    ("z1-xi", "equation", "src/controller.c",
     "w->z[0] = in->x[0] - in->yr - xi[0];",
     "w->z[0] = in->x[0] - in->yr;",
     "z_1 without -xi_1"),
    ("zi-af", "equation", "src/controller.c",
     "w->z[i] = in->x[i] - af[i - 1] - xi[i];",
     "w->z[i] = in->x[i] - 1.1 * af[i - 1] - xi[i];",
     "z_i with 1.1 af_{i-1}"),
    ("chi", "equation", "src/controller.c",
     "if (chi) *chi = 1.0 - th * th;",
     "if (chi) *chi = 1.0 - th;",
     "chi = 1 - tanh instead of 1 - tanh^2"),
    ("init-zf1", "equation", "src/controller.c",
     "y[L->zf] = in->x[0] - in->yr;",
     "y[L->zf] = in->x[0];",
     "zf_1(0) = x_1(0), not x_1(0) - yr(0)"),
    ("init-phif", "equation", "src/controller.c",
     "y[L->phif + k] = in->phi[k];",
     "y[L->phif + k] = 0;",
     "phif(0) = 0, not phi(x(0))"),
    # --- the closed-loop assembly (sections 1 and 6) ---
    ("sat-clamp", "assembly", "src/closedloop.c",
     "m->uv[j] = v > uM ? uM : v < -uM ? -uM : v;",
     "m->uv[j] = v > uM ? uM : v < -uM ? -uM : 1.1 * v;",
     "u = 1.1 v inside the limits"),
    ("dist-C", "assembly", "src/closedloop.c",
     "acc += d->sc->C[a] * y[d->off + a];",
     "acc += 1.1 * d->sc->C[a] * y[d->off + a];",
     "d = 1.1 C eta"),
    ("M-p", "assembly", "src/closedloop.c",
     "    matvec(s->inertia, tmp, p, ns);",
     "    memcpy(p, tmp, ns * sizeof *p);",
     "inertia: p = zf_n instead of M zf_n"),
    ("M-mex", "assembly", "src/closedloop.c",
     "    matvec(s->inertia, tmp, mex, ns);",
     "    memcpy(mex, tmp, ns * sizeof *mex);",
     "inertia: eps^n c_n xi_1 without M"),
    ("M-ma", "assembly", "src/closedloop.c",
     "    matvec(s->inertia, tmp, ma, ns);",
     "    memcpy(ma, tmp, ns * sizeof *ma);",
     "inertia: af_{n-1}' without M"),
    ("M-inv", "assembly", "src/closedloop.c",
     "    matvec(s->inertia_inv, tmp, q, ns);",
     "    memcpy(q, tmp, ns * sizeof *q);",
     "inertia: xi_n' without M^-1"),
    # --- the integrator (events, error weights) ---
    ("no-roots", "integrator", "src/integrator.c",
     "CK(CVodeRootInit(cv, (int)ns, root_fn));",
     "(void)root_fn;",
     "no root finding at saturation entry and exit"),
    ("root-limit", "integrator", "src/integrator.c",
     "g[j] = fabs(yy[u->vidx[j]]) - u->uM[j];",
     "g[j] = fabs(yy[u->vidx[j]]) - 0.9 * u->uM[j];",
     "saturation events at 0.9 uM"),
    # --- scenario validation ---
    ("val-sigma", "validation", "src/scn_sections.c",
     "return check_nonneg(r, at, \"sigma\", c->sigma);",
     "return CFII_OK;",
     "negative sigma accepted"),
    ("val-gamma", "validation", "src/scn_sections.c",
     "if ((rc = check_pos(r, at, \"gamma\", c->gamma))) return rc;",
     ";",
     "non-positive gamma accepted"),
    ("val-vartheta", "validation", "src/scn_sections.c",
     "if (!rc) rc = check_pos(r, AT(g.vartheta), \"vartheta\", sub->vartheta);",
     ";",
     "non-positive vartheta accepted"),
    ("val-tend", "validation", "src/scn_sections.c",
     "if (!(s->tend > s->t0))",
     "if (!(s->tend >= s->t0))",
     "time.end = time.start accepted"),
    ("val-limit", "validation", "src/scn_sections.c",
     "if ((rc = check_pos(r, iv[0], \"limit (uM)\", u->limit))) return rc;",
     ";",
     "non-positive input limit accepted"),
    # --- sweep resume and row atomicity ---
    ("resume-ioerror", "sweep", "src/batch.c",
     "row_whole(row, id, nfields, sf) && !row_failed_with(row, sf, \"io error\");",
     "row_whole(row, id, nfields, sf) && (row_failed_with(row, sf, \"io error\") || 1);",
     "resume keeps runs that failed with an I/O error"),
    ("resume-foreign", "sweep", "src/batch.c",
     "int ok = n == nfields && n > sf + 1 && !strcmp(f[0], id);",
     "int ok = n == nfields && n > sf + 1 && (strcmp(f[0], id) || 1);",
     "resume keeps a row of another run's id"),
    ("resume-nodef", "sweep", "src/batch.c",
     "        found = len > 4 && !strcmp(e->d_name + len - 4, \".row\");",
     "        found = 0 && len > 4;",
     "rows without a sweep.def adopted"),
    ("merge-ioerror", "sweep", "src/batch.c",
     "    if (nioerr && !nmissing && !ndoubled) {",
     "    if (0) {",
     "merge calls a sweep with I/O-error runs complete"),
    ("sweep-nolock", "sweep", "src/batch.c",
     "    if (!fcntl(lk->fd, lock_cmd(lk, wait ? F_SETLKW : F_SETLK), &fl)) return 0;",
     "    if (1 || !fcntl(lk->fd, lock_cmd(lk, wait ? F_SETLKW : F_SETLK), &fl)) return 0;",
     "run locks always granted"),
    ("sweep-interrupt-crashed", "sweep", "src/batch.c",
     "        if (!row && (stopping || (o->stop && *o->stop))) {",
     "        if (!row && stopping) {",
     "a run ended by a signal to the group recorded as crashed"),
    ("sweep-reread-scenario", "sweep", "src/batch.c",
     "    ro.data = o->scenario_data;",
     "    ro.data = NULL;",
     "a sweep's runs read the scenario file again"),
    ("sweep-no-pdeathsig", "sweep", "src/batch.c",
     "if (prctl(PR_SET_PDEATHSIG, SIGKILL) || getppid() != self) _exit(CFII_EINTR);",
     "if (getppid() != self) _exit(CFII_EINTR);",
     "a run outlives its sweep"),
    ("fresh-beside-sweep", "sweep", "src/batch.c",
     "busy = range_held(lk, 0, d->nruns, &held) || range_lock(lk, F_WRLCK, 0, d->nruns);",
     "busy = 0 && (range_held(lk, 0, d->nruns, &held) || range_lock(lk, F_WRLCK, 0, d->nruns));",
     "--fresh removes rows while another process holds runs"),
    ("summary-lacking", "sweep", "src/batch.c",
     "    } else if (nmissing) {",
     "    } else if (0) {",
     "a summary without some of the runs written"),
    ("def-unchecked", "sweep", "src/batch.c",
     "            whole = !strncmp(last + 6, sum, 64);",
     "            whole = 1;",
     "an edited sweep.def accepted"),
    ("lock-replaced", "sweep", "src/batch.c",
     "            if (same_dir && !o->new_lock) {",
     "            if (same_dir && 0) {",
     "a replaced sweep.lock accepted"),
    ("merge-row-kinds", "sweep", "src/batch.c",
     "            ok |= !strcmp(f[sf], row_statuses[q]);",
     "            ok = 1;",
     "a row with an unknown status merged"),
    ("merge-into-input", "sweep", "src/batch.c",
     "        const int clash = out && is_sweep_file(dirs[i], out, 0, NULL);",
     "        const int clash = 0;",
     "merge -o writes over one of its inputs"),
    # --- output atomicity (src/ofile.c) ---
    ("out-partial-as-final", "output", "src/ofile.c",
     "    cfii_status rc = end_as(o, o->partial, msg);",
     "    cfii_status rc = end_as(o, o->final, msg);",
     "a CSV cut short renamed to the final name"),
    ("out-discard-kept", "output", "src/ofile.c",
     "        fclose(o->f);\n        if (o->tmp) unlink(o->tmp);",
     "        fclose(o->f);\n        if (o->tmp) rename(o->tmp, o->partial);",
     "an invalid run's CSV kept as NAME.partial"),
    ("out-written-in-place", "output", "src/ofile.c",
     "    o->in_place = stat(path, &st) == 0 && !S_ISREG(st.st_mode);",
     "    o->in_place = stat(path, &st) == 0 || 1;",
     "every output written in place at its final name"),
    ("out-partial-commit", "output", "src/ofile.c",
     "    if (!rc && !o->in_place) o->now = o->partial;",
     "    if (!rc && !o->in_place) o->now = o->partial;\n    o->complete = o->in_place;",
     "an incomplete CSV on a device reported complete"),
    ("out-no-fsync", "output", "src/ofile.c",
     "    if (!bad && !o->in_place && fsync(fileno(f))) bad = 1, e = errno;",
     "    ;",
     "a file renamed before it is on the disk"),
    ("out-no-folder-sync", "output", "src/ofile.c",
     "    if (sync_folder(name)) {",
     "    if (0 && sync_folder(name)) {",
     "a rename not made durable"),
    ("out-meet", "output", "src/cli.c",
     "strcmp(o->summary, \"-\") && of_meet(o->summary, csv))",
     "strcmp(o->summary, \"-\") && 0)",
     "a CSV and a summary that meet through a link accepted"),
]


def sh(cmd, cwd, log=None, env=None):
    with open(log or os.devnull, "a") as f:
        return subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, env=env).returncode


def copy_tree(work):
    if os.path.exists(work):
        shutil.rmtree(work)
    os.makedirs(work)
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, check=True, capture_output=True).stdout.split(b"\0")
    for f in files:
        if not f:
            continue
        src = os.path.join(ROOT, f.decode())
        dst = os.path.join(work, f.decode())
        if not os.path.isfile(src):
            continue
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.copy2(src, dst)
    os.symlink(os.path.join(ROOT, ".deps"), os.path.join(work, ".deps"))


# Each test's time on the unmutated tree; a mutant that makes a test take
# ten times as long (and a minute at least) is stopped and counted as
# killed: a simulation that a wrong equation makes stiff or chaotic may
# otherwise run for hours. The tests themselves have no time limit.
BASE = {}


def run_tests(build, log, measure=False):
    for t in TESTS:
        t0 = time.time()
        limit = None if measure else max(60, 10 * BASE.get(t, 6))
        try:
            with open(log, "a") as f:
                rc = subprocess.run(["ctest", "-R", "^%s$" % t, "--output-on-failure"], cwd=build,
                                    stdout=f, stderr=subprocess.STDOUT, timeout=limit,
                                    start_new_session=True).returncode
        except subprocess.TimeoutExpired:
            subprocess.run(["pkill", "-KILL", "-f", build], check=False)
            return t + " (timeout)"
        if measure:
            BASE[t] = time.time() - t0
        if rc != 0:
            return t
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="comma-separated mutation ids")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--workdir", default="/tmp/cfii-mutate")
    ap.add_argument("--no-write", action="store_true", help="do not update docs/testing.md")
    a = ap.parse_args()
    muts = M
    if a.only:
        want = a.only.split(",")
        muts = [m for m in M if m[0] in want]
    if a.list:
        for m in muts:
            print("%-24s %-10s %-18s %s" % (m[0], m[1], m[2], m[5]))
        return 0
    for m in muts:
        text = open(os.path.join(ROOT, m[2])).read()
        if text.count(m[3]) != 1:
            sys.exit("mutation %s: its text occurs %d times in %s" % (m[0], text.count(m[3]), m[2]))
    work = a.workdir
    copy_tree(work)
    build = os.path.join(work, "build")
    log = os.path.join(work, "mutate.log")
    if sh(["cmake", "-S", work, "-B", build, "-DCMAKE_BUILD_TYPE=RelWithDebInfo"], work, log) or \
            sh(["cmake", "--build", build, "-j2"], work, log):
        sys.exit("the unmutated tree does not build: see " + log)
    t0 = time.time()
    first = run_tests(build, log, measure=True)
    if first:
        sys.exit("the unmutated tree fails %s: see %s" % (first, log))
    print("baseline: every test passes (%.0f s)" % (time.time() - t0), flush=True)
    results = []
    for m in muts:
        mid, cat, path, old, new, what = m
        f = os.path.join(work, path)
        orig = open(f).read()
        open(f, "w").write(orig.replace(old, new, 1))
        t0 = time.time()
        if sh(["cmake", "--build", build, "-j2"], work, log):
            res = ("did not build", None)
        else:
            killer = run_tests(build, log)
            res = ("killed", killer) if killer else ("SURVIVED", None)
        open(f, "w").write(orig)
        os.utime(f)
        results.append((m, res))
        print("%-24s %-10s %s%s (%.0f s)" % (mid, cat, res[0], " by " + res[1] if res[1] else "",
                                           time.time() - t0), flush=True)
    sh(["cmake", "--build", build, "-j2"], work, log)
    valid = [(m, r) for m, r in results if r[0] != "did not build"]
    killed = [x for x in valid if x[1][0] == "killed"]
    lines = ["<!-- mutate.py: begin (written by tests/mutate.py; do not edit by hand) -->", ""]
    lines.append("Run of %s at %s: **%d of %d mutations killed (%.0f %%)**." % (
        "tests/mutate.py", time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), len(killed),
        len(valid), 100.0 * len(killed) / max(1, len(valid))))
    lines.append("")
    cats = []
    for m, _ in valid:
        if m[1] not in cats:
            cats.append(m[1])
    lines.append("| category | mutations | killed |")
    lines.append("|---|---|---|")
    for c in cats:
        n = [x for x in valid if x[0][1] == c]
        k = [x for x in n if x[1][0] == "killed"]
        lines.append("| %s | %d | %d |" % (c, len(n), len(k)))
    lines.append("")
    lines.append("| id | file | mutation | result |")
    lines.append("|---|---|---|---|")
    for m, r in results:
        lines.append("| `%s` | `%s` | %s | %s |" % (m[0], m[2], m[5],
                                                   r[0] + (" by `%s`" % r[1] if r[1] else "")))
    lines.append("")
    lines.append("<!-- mutate.py: end -->")
    block = "\n".join(lines)
    print("\n" + block)
    if not a.no_write and not a.only:
        p = os.path.join(ROOT, "docs", "testing.md")
        text = open(p).read() if os.path.exists(p) else ""
        b, e = "<!-- mutate.py: begin", "<!-- mutate.py: end -->"
        if b in text and e in text:
            text = text[:text.index(b)] + block + text[text.index(e) + len(e):]
        else:
            text += "\n" + block + "\n"
        open(p, "w").write(text)
        print("\nwrote", p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
