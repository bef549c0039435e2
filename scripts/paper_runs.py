# What scripts/paper-comparison.py and scripts/paper-findings.py share about the fdbench runs
# they read: the command line's LABEL=RESULTS pairs, reading a run's table and the error exit.
import json, os, sys

DEFAULT_RUNS = ['learned=results', 'stand-ins=results/standins']


def die(msg):
  sys.exit(f'{os.path.basename(sys.argv[0])}: {msg}')


def parse_runs(args):
  """[(label, results folder)] from LABEL=RESULTS arguments, the default runs when none"""
  runs = []
  for a in args or DEFAULT_RUNS:
    if '=' not in a: die(f"'{a}': expected LABEL=RESULTS")
    runs.append(tuple(a.split('=', 1)))
  return runs


def read_table(res, name, required=True):
  """RESULTS/tables/NAME.json parsed; None when it is absent and not required"""
  path = f'{res}/tables/{name}.json'
  if not os.path.exists(path):
    if required: die(f'{res} has no tables/{name}.json')
    return None
  try:
    return json.load(open(path))
  except (OSError, ValueError) as e:
    die(f'cannot read {path}: {e}')
