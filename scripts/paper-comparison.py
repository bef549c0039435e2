# Prints the README's comparison of Tables 1 and 2 (bACC seen / unseen, every method): the
# paper's (scripts/paper_numbers.py) beside one or more
# fdbench runs, each read from RESULTS/tables/{table1_libero10,table2_vlabench}.json. The
# runs' policies are matched by position (openvla, pi0 on LIBERO-10; pi05 on VLABench), so a
# learned-policy run and a stand-in run sit side by side. Usage:
#   python3 scripts/paper-comparison.py [LABEL=RESULTS ...]
#       default: learned=results stand-ins=results/standins
#   python3 scripts/paper-comparison.py --delta QUICK FULL
#       Hide-and-Seek's bACC in QUICK's tables minus FULL's, per policy and split (the quick
#       preset is sized to stay within 0.1 of the full preset)
import sys

from paper_numbers import POLICIES, SUCCESS_RATES as PAPER_SR, TABLES_1_2 as P
from paper_runs import die, parse_runs, read_table

TABLES = [('table1_libero10', 2), ('table2_vlabench', 1)]


def load(res):
  """{method: [(seen cell, unseen cell, seen mean, unseen mean) per policy]}, [policy heads]"""
  rows, heads = {}, []
  for t, n in TABLES:
    path = f'{res}/tables/{t}.json'
    j = read_table(res, t)
    cols = j['columns']
    b = [i for i, c in enumerate(cols) if c[-1] == 'bACC']
    if len(b) != 2 * n or any(cols[b[2 * k]][1] != 'Seen' or cols[b[2 * k + 1]][1] != 'Unseen' for k in range(n)):
      die(f'{path}: expected {n} policies with Seen and Unseen bACC columns')
    for k in range(n):
      heads.append(cols[b[2 * k]][0])
    for r in j['rows']:
      def cell(c):
        if c['mean'] is None: return ('-' if not c['text'] else c['text']), None
        return f"{c['mean']:.3f}" + (f" ± {c['sd']:.3f}" if c['sd'] is not None else ''), c['mean']
      for k in range(n):
        (s, sm), (u, um) = cell(r[b[2 * k]]), cell(r[b[2 * k + 1]])
        rows.setdefault(r[0]['text'], []).append((s, u, sm, um))
  return rows, heads


def compare(runs):
  loaded = [(label, *load(res)) for label, res in runs]
  names = list(loaded[0][1])
  for _, rows, _ in loaded[1:]:
    names += [n for n in rows if n not in names]
  head = ['Method']
  for k, pol in enumerate(POLICIES):
    head.append(f'{pol}: paper (SR {PAPER_SR[k]})')
    for label, _, heads in loaded:
      head.append(f'{label}: {heads[k]}')
  print('| ' + ' | '.join(head) + ' |')
  print('|---' * len(head) + '|')
  for name in names:
    p = P.get(name, [None] * len(POLICIES))
    cells = [name]
    for k in range(len(POLICIES)):
      cells.append('-' if p[k] is None else f'{p[k][0]:.3f} / {p[k][1]:.3f}')
      for _, rows, _ in loaded:
        o = rows.get(name)
        cells.append('-' if o is None else f'{o[k][0]} / {o[k][1]}')
    print('| ' + ' | '.join(cells) + ' |')


def delta(quick, full):
  (q, qh), (f, _) = load(quick), load(full)
  name = 'Hide-and-Seek (ours)'
  if name not in q or name not in f: die(f'no {name} row in both runs')
  worst = 0.0
  print('| Policy | split | quick | full | quick - full |')
  print('|---|---|---|---|---|')
  for k, h in enumerate(qh):
    for s, label in [(2, 'seen'), (3, 'unseen')]:
      a, b = q[name][k][s], f[name][k][s]
      if a is None or b is None: die(f'{h} {label}: no Hide-and-Seek bACC in both runs')
      worst = max(worst, abs(a - b))
      print(f'| {h.split(" ")[0]} | {label} | {a:.3f} | {b:.3f} | {a - b:+.3f} |')
  print(f'\nlargest |quick - full|: {worst:.3f}')


args = sys.argv[1:]
if args[:1] == ['--delta']:
  if len(args) != 3: die('usage: --delta QUICK_RESULTS FULL_RESULTS')
  delta(args[1], args[2])
else:
  compare(parse_runs(args))
