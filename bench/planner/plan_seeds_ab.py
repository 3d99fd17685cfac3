#!/usr/bin/python3
"""Side-by-side planning benchmark of two `uamp` binaries on one task over planner seeds.

For every seed the task is planned with "optimizer" AUGLAG and "none" by binary A, then by binary
B (alternating, so that a drifting machine load hits both alike), each run pinned to one CPU with
taskset. Prints, per binary: the planning and optimisation times (the plans' own timing), the
process's CPU time, the optimisation time of the steps that are optimised, the optimised/simplified
path-length ratios (whole task and per step), the motion duration and the goal-error fractions;
then the CPU-time ratio B/A paired by seed.

    python3 bench/planner/plan_seeds_ab.py A/uamp B/uamp [--task examples/cabinet.json]
        [--seeds 20] [--cpu 1] [--out DIR]
"""
import argparse, json, os, statistics, subprocess, tempfile, time

parser = argparse.ArgumentParser()
parser.add_argument('a')
parser.add_argument('b')
parser.add_argument('--task', default=os.path.join(os.path.dirname(__file__), '../../examples/cabinet.json'))
parser.add_argument('--seeds', type=int, default=20)
parser.add_argument('--cpu', default='1')
parser.add_argument('--out', default=None)
args = parser.parse_args()
out = args.out or tempfile.mkdtemp(prefix='plan_seeds_ab_')
task = json.load(open(args.task))
task_dir = os.path.dirname(os.path.abspath(args.task))

def run(binary, task_file, plan_file):
    start = time.time()
    p = subprocess.Popen(['taskset', '-c', args.cpu, binary, 'plan', task_file, '-o', plan_file],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, _, usage = os.wait4(p.pid, 0)
    return json.load(open(plan_file)), usage.ru_utime + usage.ru_stime, time.time() - start

rows = []
for seed in range(1, args.seeds + 1):
    for optimizer in ['AUGLAG', 'none']:
        t = json.loads(json.dumps(task))
        t.setdefault('planner', {})
        t['planner']['seed'] = seed
        t['planner']['optimizer'] = optimizer
        # Next to the original, so that relative paths in the task still resolve.
        task_file = os.path.join(task_dir, f'.plan_seeds_ab_{os.getpid()}.json')
        json.dump(t, open(task_file, 'w'))
        try:
            for tag, binary in (('A', args.a), ('B', args.b)):
                plan, cpu, wall = run(binary, task_file, os.path.join(out, f'{tag}_{seed}_{optimizer}.json'))
                steps = plan['steps']
                rows.append({'tag': tag, 'seed': seed, 'optimizer': optimizer, 'status': plan['status'],
                             'cpu': cpu, 'wall': wall, 'timing': plan.get('timing', {}),
                             'step_optimization_s': [s.get('timing', {}).get('optimization_s', 0.0) for s in steps],
                             'outcome': [s['metrics']['optimizer_outcome'] for s in steps],
                             'length': [s['metrics']['path_length'] for s in steps],
                             'duration': [s['metrics']['duration_s'] for s in steps],
                             'goal_error_fraction': [s['metrics'].get('goal_error_fraction') for s in steps]})
        finally:
            os.remove(task_file)
json.dump(rows, open(os.path.join(out, 'rows.json'), 'w'))

median = statistics.median
for tag in 'AB':
    opt = [r for r in rows if r['tag'] == tag and r['optimizer'] == 'AUGLAG']
    none = {r['seed']: r for r in rows if r['tag'] == tag and r['optimizer'] == 'none'}
    steps = [t for r in opt for t, o in zip(r['step_optimization_s'], r['outcome']) if o]
    ratio = [sum(r['length']) / sum(none[r['seed']]['length']) for r in opt]
    per_step = [median(r['length'][i] / none[r['seed']]['length'][i] for r in opt)
                for i in range(len(opt[0]['length']))]
    fractions = [max(f for f in r['goal_error_fraction'] if f is not None)
                 for r in opt if any(f is not None for f in r['goal_error_fraction'])]
    print(f"{tag}: {sum(r['status'] == 'success' for r in opt)}/{len(opt)} planned; planning median "
          f"{median(r['timing']['planning_s'] for r in opt):.3f} s wall, CPU {median(r['cpu'] for r in opt):.3f} s; "
          f"optimisation {median(r['timing']['optimization_s'] for r in opt):.3f} s; optimised steps median "
          f"{1000 * median(steps):.1f} ms")
    print(f"   length optimised/none: task {median(ratio):.3f} [{min(ratio):.3f}, {max(ratio):.3f}]; per step "
          + ' '.join(f'{x:.3f}' for x in per_step))
    print(f"   duration {median(sum(r['duration']) for r in opt):.2f} s (none "
          f"{median(sum(r['duration']) for r in none.values()):.2f} s); largest goal error fraction "
          + (f"{max(fractions):.2g}" if fractions else "not reported"))
a = {r['seed']: r for r in rows if r['tag'] == 'A' and r['optimizer'] == 'AUGLAG'}
b = {r['seed']: r for r in rows if r['tag'] == 'B' and r['optimizer'] == 'AUGLAG'}
print(f"CPU time B/A paired by seed: median {median(b[s]['cpu'] / a[s]['cpu'] for s in a):.3f}")
print(f"rows: {os.path.join(out, 'rows.json')}")
