# Prints the README's comparison of Tables 1 and 2 with the paper (bACC seen / unseen): ours
# from RESULTS/tables/{table1_libero10,table2_vlabench}.json, the paper's from its Tables 1
# and 2 (Hide-and-Seek, arXiv text in the team's shared seed). Usage:
#   python3 scripts/paper-comparison.py [RESULTS]   (default: results)
import json, sys
res = sys.argv[1] if len(sys.argv) > 1 else 'results'
P = {  # paper: (openvla seen, unseen), (pi0 seen, unseen), (pi05 seen, unseen); bACC
 'Hide-and-Seek (ours)': [(0.852,0.834),(0.885,0.892),(0.856,0.713)],
 'Mahalanobis': [(0.670,0.513),(0.788,0.634),(0.637,0.611)],
 'k-NN (cosine)': [(0.758,0.639),(0.580,0.623),(0.535,0.704)],
 'PCA-KMeans': [(0.534,0.486),(0.591,0.461),(0.642,0.616)],
 'RND': [(0.526,0.509),(0.706,0.520),(0.628,0.551)],
 'LogpZO': [(0.658,0.545),(0.786,0.681),(0.618,0.674)],
 'Cluster Entropy': [(0.552,0.570),(0.548,0.732),(0.629,0.526)],
 'EigenScore': [(0.663,0.671),(0.691,0.613),(0.553,0.566)],
 'STAC': [(0.665,0.624),(0.619,0.490),(0.615,0.591)],
 'ACE': [(0.607,0.604),(0.672,0.609),(0.596,0.591)],
 'SAFE-LSTM': [(0.670,0.686),(0.774,0.609),(0.629,0.484)],
 'SAFE-MLP': [(0.823,0.775),(0.870,0.801),(0.788,0.641)],
 'Max NLL': [(0.494,0.525),None,None],
 'Mean NLL': [(0.506,0.495),None,None],
 'Max Entropy': [(0.514,0.521),None,None],
 'Mean Entropy': [(0.513,0.491),None,None],
}
def load(t):
  j = json.load(open(f'{res}/tables/{t}.json'))
  cols = [' / '.join(c) for c in j['columns']]
  return j, cols
ours = {}
heads = []
for t, pols in [('table1_libero10', ['openvla', 'pi0']), ('table2_vlabench', ['pi05'])]:
  j, cols = load(t)
  for pol in pols:
    ci = [i for i, c in enumerate(cols) if c.startswith(pol + ' ') and c.endswith('bACC')]
    heads.append(cols[ci[0]].split(' / ')[0])
    for r in j['rows']:
      name = r[0]['text']
      def f(c):
        if c['mean'] is None: return '-' if not c['text'] else c['text']
        return f"{c['mean']:.3f}" + (f" ± {c['sd']:.3f}" if c['sd'] is not None else '')
      ours.setdefault(name, []).append((f(r[ci[0]]), f(r[ci[1]])))
print('| Method | ' + ' | '.join(f'{h}: paper | ours' for h in heads) + ' |')
print('|---|' + '---|---|' * len(heads))
for name, o in ours.items():
  p = P.get(name, [None] * 3)
  cells = []
  for k in range(len(heads)):
    cells.append('-' if p[k] is None else f'{p[k][0]:.3f} / {p[k][1]:.3f}')
    cells.append(f'{o[k][0]} / {o[k][1]}')
  print(f'| {name} | ' + ' | '.join(cells) + ' |')
