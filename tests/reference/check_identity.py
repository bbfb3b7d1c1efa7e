#!/usr/bin/env python3
# Independent check of the design algebra: along a trajectory of a plant that
# is exactly in the model class, r_i = zf_i' - S_i + phif_i.(Theta_i - theta_i)
# + dhat_i - d^f_i must equal r_i(0) exp(-t/tau) for every channel i < n.
import sys, numpy as np
import os
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import ref
sets = ['disturbances.d1.init.0=0', 'disturbances.d1.init.1=0', 'time.end=3'] + sys.argv[1:]
m = ref.build(os.path.join(HERE, '..', 'data', 'ref', 'rhs_n3.yaml'), sets)
L = m.layout(); ix = {n: i for i, n in enumerate(L)}
theta = {1: np.array([0.5, -0.7]), 2: np.array([0.4])}
s = m.subs[0]; tau = m.tau
ts = list(np.linspace(0, 3, 61)); rec = []
ref.Integrator(m, 1e-11, 1e-13).run(ts, lambda t, y: rec.append((t, y.copy())))
res = {1: [], 2: []}
for t, y in rec:
    _, v = m.rhs(t, y, None, want=True)
    yr = 0.3*np.sin(t)
    xi = [y[ix['s.xi%d' % k]] for k in (1, 2, 3, 4)]
    zf = [y[ix['s.zf%d' % k]] for k in (1, 2, 3, 4)]
    af = [y[ix['s.af%d' % k]] for k in (1, 2, 3)]
    x = [y[ix['x1']], y[ix['x2']], y[ix['x3']]]
    z = [x[0] - yr - xi[0], x[1] - af[0] - xi[1]]
    k = s.k
    for i in (1, 2):
        zfd = (z[i-1] - zf[i-1]) / tau
        S = -(zf[i-2] if i > 1 else 0) - k[i-1]*zf[i-1] + zf[i]
        q = len(theta[i])
        phif = np.array([y[ix['s.phif%d_%d' % (i, kk+1)]] for kk in range(q)])
        Th = np.array([v['s.est%d_%d' % (i, kk+1)] for kk in range(q)])
        dh = v.get('s.dhat%d' % i, 0.0)
        res[i].append(zfd - S + phif @ (Th - theta[i]) + dh)
for i in (1, 2):
    r = np.array(res[i]); pred = r[0]*np.exp(-np.array([t for t, _ in rec])/tau)
    print('channel', i, 'r(0)=%.6g' % r[0], 'max |r - r0 exp(-t/tau)| = %.3g' % np.max(np.abs(r - pred)))
