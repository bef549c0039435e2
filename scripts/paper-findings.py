# Prints the README's finding-by-finding check of the paper's claims: for each claim, the
# paper's own numbers and each run's, read from RUN/tables/*.json, with whether the run
# reproduces it by the rule in the claim's text below. Usage:
#   python3 scripts/paper-findings.py [LABEL=RESULTS ...]
#       default: learned=results stand-ins=results/standins
# Policies are named by their columns with any "-bc" dropped, so learned and stand-in runs
# line up. A run without a table (the quick preset runs some ablations on pi0 only) shows
# what it has.
import sys

from paper_numbers import ABLATIONS, POLICIES, TABLES_1_2
from paper_runs import parse_runs, read_table

# the paper's Tables 1-2 as {policy: {method: (seen, unseen)}}, and its ablations
PAPER = dict(ABLATIONS, t1={p: {m: v[k] for m, v in TABLES_1_2.items() if v[k] is not None}
                            for k, p in enumerate(POLICIES)})
OOD = ['Mahalanobis', 'k-NN (cosine)', 'PCA-KMeans', 'RND', 'LogpZO']
MULTI = ['Cluster Entropy', 'EigenScore', 'STAC', 'ACE']
CLASSIFIERS = ['SAFE-LSTM', 'SAFE-MLP']
HNS = 'Hide-and-Seek (ours)'


def pol_name(head):
  return head.split(' (')[0].removesuffix('-bc')


def load(res, t, required=False):
  """{row name: {(policy, column labels...): mean}}, or None when the run has no such table"""
  j = read_table(res, t, required)
  if j is None: return None
  out = {}
  for r in j['rows']:
    cells = {}
    for c, v in zip(j['columns'][1:], r[1:]):
      if c[0] and v.get('mean') is not None:
        cells[(pol_name(c[0]),) + tuple(x for x in c[1:] if x)] = v['mean']
    out[r[0]['text']] = cells
  return out


def row(t, prefix):
  for name, cells in t.items():
    if name.startswith(prefix): return cells
  return {}


def policies(t, key):
  return [k[0] for k in t[next(iter(t))] if k[1:] == key] if t else []


def yes(ok):
  return '**yes**' if ok else '**no**'


def main_tables(res):
  """{policy: {method: (seen, unseen)}} from Tables 1 and 2"""
  out = {}
  for name in ['table1_libero10', 'table2_vlabench']:
    t = load(res, name, required=True)
    for method, cells in t.items():
      for k, v in cells.items():
        if k[1:] in [('Seen', 'bACC'), ('Unseen', 'bACC')]:
          out.setdefault(k[0], {}).setdefault(method, [None, None])[0 if k[1] == 'Seen' else 1] = v
  return {p: {m: tuple(v) for m, v in ms.items() if None not in v} for p, ms in out.items()}


def lead(t1, split):
  parts, ok = [], True
  for p, ms in t1.items():
    order = sorted(ms, key=lambda m: -ms[m][split])
    if HNS not in ms: continue
    rank = order.index(HNS) + 1
    ok &= rank == 1
    best = order[0] if rank > 1 else order[1]
    parts.append(f'{p} {ms[HNS][split]:.3f}, rank {rank} of {len(order)} ({"next" if rank == 1 else "best"}: {best} {ms[best][split]:.3f})')
  return '; '.join(parts) + f' - {yes(ok)}'


def mean(xs):
  xs = list(xs)
  return sum(xs) / len(xs) if xs else float('nan')


def ood_drop(t1):
  d = mean(ms[m][0] - ms[m][1] for ms in t1.values() for m in OOD if m in ms)
  h = mean(ms[HNS][0] - ms[HNS][1] for ms in t1.values() if HNS in ms)
  return f'OOD seen - unseen {d:+.3f} on average, Hide-and-Seek {h:+.3f} - {yes(d > 0.05 and d > h)}'


def multi_vs_classifiers(t1):
  ms_ = mean((ms[m][0] + ms[m][1]) / 2 for ms in t1.values() for m in MULTI if m in ms)
  cl = mean((ms[m][0] + ms[m][1]) / 2 for ms in t1.values() for m in CLASSIFIERS if m in ms)
  return f'multi-sampling {ms_:.3f}, SAFE classifiers {cl:.3f} (mean bACC) - {yes(ms_ < cl)}'


def loss_rows(res):
  t = load(res, 'ablation_loss')
  if t is None: return None
  a = {'inter': row(t, 'L_inter only'), 'intra': row(t, 'L_intra only'), 'both': row(t, 'L_inter + L_intra')}
  return {p: {k: v[(p, 'bACC avg')] for k, v in a.items()} for p in policies(t, ('bACC avg',))}


def loss_cell(d):
  if not d: return 'not run'
  ok = all(v['both'] > v['inter'] > v['intra'] for v in d.values())
  return '; '.join(f"{p} inter {v['inter']:.3f}, intra {v['intra']:.3f}, both {v['both']:.3f}" for p, v in d.items()) + \
      f' - {yes(ok)} (both > inter > intra)'


def uniform_cell(res):
  t = load(res, 'ablation_uniform')
  if t is None: return 'not run'
  u, o = row(t, 'Uniform'), row(t, 'Hide-and-Seek')
  ps = policies(t, ('bACC avg',))
  d = {p: o[(p, 'bACC avg')] - u[(p, 'bACC avg')] for p in ps}
  return '; '.join(f"{p} {u[(p, 'bACC avg')]:.3f} -> {o[(p, 'bACC avg')]:.3f} ({d[p]:+.3f})" for p in ps) + \
      f' - {yes(all(x > 0.05 for x in d.values()))}'


def backbone_cell(d):
  if not d: return 'not run'
  ok, parts = True, []
  for p, v in d.items():
    order = sorted(v, key=lambda k: -v[k])
    parts.append(f'{p} ' + ' > '.join(f'{k} {v[k]:.3f}' for k in order))
    ok &= order[-1] == 'MLP' and v['Transformer'] < min(v['LSTM'], v['GRU'])
  return '; '.join(parts) + f' - {yes(ok)} (MLP last, LSTM and GRU above the Transformer)'


def backbone_rows(res):
  t = load(res, 'ablation_architecture')
  if t is None: return None
  return {p: {k.split(' ')[0]: c[(p, 'bACC avg')] for k, c in t.items()} for p in policies(t, ('bACC avg',))}


def proxy_rows(res):
  t = load(res, 'ablation_onset_proxy')
  if t is None: return None
  rows = {'oracle': row(t, 'Oracle'), 't_max': row(t, 't_max'), 't_onset': row(t, 't_onset')}
  return {p: {k: (c[(p, 'Estimated onset')], c[(p, 'Seen', 'bACC')], c[(p, 'Unseen', 'bACC')]) for k, c in rows.items()}
          for p in policies(t, ('Estimated onset',))}


def proxy_cell(d):
  if not d: return 'not run'
  ok, parts = True, []
  for p, v in d.items():
    avg = {k: (x[1] + x[2]) / 2 for k, x in v.items()}
    gap = {k: v[k][0] - v['oracle'][0] for k in ('t_max', 't_onset')}
    parts.append(f"{p} onset oracle {v['oracle'][0]:.3f}, t_max {gap['t_max']:+.3f}, t_onset {gap['t_onset']:+.3f}; "
                 f"bACC {avg['oracle']:.3f} / {avg['t_max']:.3f} / {avg['t_onset']:.3f}")
    ok &= abs(gap['t_onset']) < abs(gap['t_max']) and avg['t_onset'] > avg['t_max']
  return '; '.join(parts) + f' - {yes(ok)} (t_onset nearer the oracle and better than t_max)'


def threshold_rows(res):
  t = load(res, 'ablation_thresholding')
  if t is None: return None
  rows = {'fixed': row(t, 'Fixed'), 'split': row(t, 'Split CP'), 'functional': row(t, 'Functional CP (ours)')}
  return {p: {k: (c[(p, 'Seen', 'bACC')], c[(p, 'Unseen', 'bACC')]) for k, c in rows.items()}
          for p in policies(t, ('Seen', 'bACC'))}


def threshold_cell(d):
  if not d: return 'not run'
  avg = {p: {k: (x[0] + x[1]) / 2 for k, x in v.items()} for p, v in d.items()}
  worst = {k: min(a[k] for a in avg.values()) for k in ('fixed', 'split', 'functional')}
  ok = worst['functional'] >= max(worst['fixed'], worst['split'])
  return '; '.join(f"{p} fixed {a['fixed']:.3f}, split {a['split']:.3f}, functional {a['functional']:.3f}" for p, a in avg.items()) + \
      f' - {yes(ok)} (functional CP has the best worst policy)'


def paper_column():
  t1, uniform = PAPER['t1'], PAPER['uniform']  # the paper states the uniform gain relative, as a fraction
  uni = '; '.join(f'{p} +{v * 100:.1f} %' for p, v in uniform.items()) + f' - {yes(all(v > 0.05 for v in uniform.values()))}'
  return [lead(t1, 0), lead(t1, 1), ood_drop(t1), multi_vs_classifiers(t1), loss_cell(PAPER['loss']), uni,
          backbone_cell(PAPER['backbone']), proxy_cell(PAPER['proxy']), threshold_cell(PAPER['threshold'])]


def run_column(res):
  t1 = main_tables(res)
  return [lead(t1, 0), lead(t1, 1), ood_drop(t1), multi_vs_classifiers(t1), loss_cell(loss_rows(res)),
          uniform_cell(res), backbone_cell(backbone_rows(res)), proxy_cell(proxy_rows(res)),
          threshold_cell(threshold_rows(res))]


CLAIMS = ["Hide-and-Seek leads on seen tasks (bACC)", "Hide-and-Seek leads on unseen tasks (bACC)",
          "OOD methods drop on unseen tasks (more than Hide-and-Seek, by over 0.05)",
          "multi-sampling below the classifiers (mean of seen and unseen bACC)",
          "L_inter + L_intra beats either alone (bACC avg)", "uniform labelling is worse (by over 0.05 bACC avg)",
          "backbone order (bACC avg)", "onset proxy against the oracle (estimated onset; bACC avg)",
          "threshold stability (bACC avg)"]

cols = [('paper', paper_column())] + [(label, run_column(res)) for label, res in parse_runs(sys.argv[1:])]
print('| Claim | ' + ' | '.join(c[0] for c in cols) + ' |')
print('|---' * (len(cols) + 1) + '|')
for i, claim in enumerate(CLAIMS):
  print(f'| {claim} | ' + ' | '.join(c[1][i] for c in cols) + ' |')
