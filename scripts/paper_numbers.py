# The paper's numbers that fdbench's runs are set beside (Hide-and-Seek, the arXiv text in the
# team's shared seed): Tables 1 and 2, and the ablation tables of its main text and appendix.
# Read by scripts/paper-comparison.py and scripts/paper-findings.py.

POLICIES = ['openvla', 'pi0', 'pi05']  # LIBERO-10, LIBERO-10, VLABench
SUCCESS_RATES = ['51.0%', '84.2%', '40.3%']

# Tables 1 and 2: bACC (seen, unseen) per method and policy; None where the paper has no entry
# (token statistics exist for openvla only)
TABLES_1_2 = {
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

ABLATIONS = {
  # component analysis: bACC averaged over seen and unseen tasks
  'loss': {'openvla': {'inter': 0.825, 'intra': 0.579, 'both': 0.843}, 'pi0': {'inter': 0.856, 'intra': 0.601, 'both': 0.888}},
  'uniform': {'openvla': 0.194, 'pi0': 0.186},  # "+19.4 % / +18.6 % bACC" of ours over uniform labelling
  # architecture: bACC averaged over seen and unseen tasks
  'backbone': {'openvla': {'MLP': 0.765, 'GRU': 0.834, 'Transformer': 0.804, 'LSTM': 0.843},
               'pi0': {'MLP': 0.743, 'GRU': 0.893, 'Transformer': 0.824, 'LSTM': 0.888}},
  # onset proxy (appendix): estimated onset (normalised), bACC seen, bACC unseen
  'proxy': {'openvla': {'oracle': (0.401, 0.854, 0.836), 't_max': (0.508, 0.845, 0.803), 't_onset': (0.417, 0.852, 0.834)},
            'pi0': {'oracle': (0.478, 0.853, 0.924), 't_max': (0.546, 0.859, 0.854), 't_onset': (0.470, 0.885, 0.892)}},
  # thresholding strategies (appendix): bACC seen, unseen
  'threshold': {'openvla': {'fixed': (0.859, 0.792), 'split': (0.850, 0.833), 'functional': (0.852, 0.834)},
                'pi0': {'fixed': (0.827, 0.707), 'split': (0.729, 0.703), 'functional': (0.885, 0.892)}},
}
