#!/usr/bin/env python3
"""The pressure-solve tables of papers/scaling (standard library only).

    analyze.py pressure.csv pressure-bed.csv > tables.md     the tables
    analyze.py --bed 'out/scaling/bed-*.json' --bed-csv F    the bed benches' JSONs as one CSV
    analyze.py --check out/scaling/quick.csv                 exit 1 unless every case's iterations
                                                             are pressure.csv's
    analyze.py --plot pressure.csv                           pressure.png (needs matplotlib)
    analyze.py --threads 'out/scaling/threads/*.json' --threads-csv F
                                                             the thread benches' JSONs as one CSV
    analyze.py --threads-table threads.csv                   the strong-scaling tables
    analyze.py --sizes-table sizes.csv                       cost per particle-step against N
    analyze.py --threads-plot threads.csv                    threads.png (needs matplotlib)
    analyze.py --sizes-plot sizes.csv profile.csv            sizes.png: cost per particle-step against N, and
                                                             the profile's stages at 100k and 1M (matplotlib)
    analyze.py --memory-table memory.csv                     storage order and huge pages at 100k and 1M
    analyze.py --peers-table peers.csv                       polydem against LAMMPS at its best, per cell
    perf script | analyze.py --profile-stacks BENCH.json     one profiled bench's stages as CSV rows
    analyze.py --profile-csv 'out/scaling/profile/*.csv'     those rows as one CSV (profile.csv)
    analyze.py --profile-table profile.csv                   ns per particle-step per stage, 100k against 1M

Times are medians over the interleaved rounds with the order-statistic interval of the median
(the k-th smallest to the k-th largest; for 6 rounds k = 1, a 96.9% interval) and the least.
"""

import csv
import glob
import json
import math
import os
import re
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def interval(xs):
    """The order-statistic interval of the median: for n <= 8, [min, max] (>= 93.75% for n >= 5)."""
    s = sorted(xs)
    n = len(s)
    k = 1
    # the largest k whose interval keeps >= 95% confidence: P(k <= B <= n-k), B ~ Bin(n, 1/2)
    while k + 1 <= (n + 1) // 2:
        conf = 1 - 2 * sum(math.comb(n, j) for j in range(k + 1)) / 2 ** n
        if conf < 0.95:
            break
        k += 1
    return s[k - 1], s[n - k]


def cube_table(path):
    rows = list(csv.DictReader(open(path)))
    cases = {}
    for r in rows:
        cases.setdefault((int(r['grid']), r['preconditioner'], int(r['threads'])), []).append(r)
    out = ['| grid | cells | preconditioner | threads | iterations | solve s: median [interval] | least | '
           'ns per cell per iteration | 2 threads / 1 |', '|---|---|---|---|---|---|---|---|---|']
    for (g, kind, t), rs in sorted(cases.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2])):
        solve = [float(r['solve_s']) for r in rs]
        its = sorted({int(r['iterations']) for r in rs})
        med, (lo, hi) = statistics.median(solve), interval(solve)
        cells = int(rs[0]['cells'])
        one = cases.get((g, kind, 1))
        speed = statistics.median(float(r['solve_s']) for r in one) / med if one and t != 1 else None
        out.append(f"| {g}³ | {cells} | {kind} | {t} | {'/'.join(map(str, its))} | {med:.4f} [{lo:.4f}, {hi:.4f}] "
                   f"| {min(solve):.4f} | {med / cells / its[0] * 1e9:.1f} | "
                   f"{'' if speed is None else f'{speed:.2f}'} |")
    return out


def bed_rows(pattern):
    rows = []
    for path in sorted(glob.glob(pattern)):
        m = re.search(r'bed-(\w+)-t(\d+)-r(\d+)\.json$', path)
        if not m:
            continue
        s = json.load(open(path))['strategies'][0]
        p = s['pressure']
        rows.append(dict(preconditioner=m.group(1), threads=int(m.group(2)), round=int(m.group(3)),
                         steps=s['steps'], seconds_per_step=s['seconds_per_step'],
                         gas_seconds_per_step=s['stage_seconds']['gas'], solves=p['solves'],
                         iterations=p['iterations'], solve_seconds=p['seconds'], state_hash=s['state_hash']))
    return rows


def bed_table(path):
    rows = list(csv.DictReader(open(path)))
    cases = {}
    for r in rows:
        cases.setdefault((r['preconditioner'], int(r['threads'])), []).append(r)
    out = ['| preconditioner | threads | iterations per solve | ms per solve: median [interval] | '
           'gas stage ms per step: median | step ms: median [interval] |', '|---|---|---|---|---|---|']
    for (kind, t), rs in sorted(cases.items()):
        per_solve = [float(r['solve_seconds']) / int(r['solves']) * 1e3 for r in rs]
        its = {int(r['iterations']) / int(r['solves']) for r in rs}
        step = [float(r['seconds_per_step']) * 1e3 for r in rs]
        gas = [float(r['gas_seconds_per_step']) * 1e3 for r in rs]
        (plo, phi), (slo, shi) = interval(per_solve), interval(step)
        out.append(f"| {kind} | {t} | {'/'.join(f'{i:.2f}' for i in sorted(its))} | "
                   f"{statistics.median(per_solve):.4f} [{plo:.4f}, {phi:.4f}] | {statistics.median(gas):.4f} | "
                   f"{statistics.median(step):.4f} [{slo:.4f}, {shi:.4f}] |")
    return out


STAGES = ('neighbor', 'contact', 'integrate', 'gas')
CASE_ORDER = ('gas', 'l1_N20k', 'l1_N100k', 'l8_N20k', 'l8_N100k', 'bed', 'l1_N200k', 'l1_N1M', 'l8_N200k', 'l8_N1M')
SIZES = (('20k', 2e4), ('100k', 1e5), ('200k', 2e5), ('1M', 1e6))
CASE_NAMES = {'gas': 'granular gas (default scene), 20k', 'l1_N20k': 'mixing layer λ1, 20k',
              'l1_N100k': 'mixing layer λ1, 100k', 'l8_N20k': 'mixing layer λ8, 20k',
              'l8_N100k': 'mixing layer λ8, 100k', 'bed': 'Goldschmidt narrow bed, gas'}


def thread_rows(pattern):
    rows = []
    for path in sorted(glob.glob(pattern)):
        m = re.search(r'/([A-Za-z0-9_]+)-(\w+?)-t(\d+)-r(\d+)\.json$', path)
        if not m:
            continue
        d = json.load(open(path))
        s = d['strategies'][0]
        row = dict(case=m.group(1), code=m.group(2), threads=int(m.group(3)), round=int(m.group(4)),
                   particles=s['particles'], steps=s['steps'], ms_per_step=s['seconds_per_step'] * 1e3,
                   cpu_ms_per_step=s['cpu_seconds_per_step'] * 1e3)
        for st in STAGES:
            row[f'{st}_ms'] = s['stage_seconds'][st] * 1e3
        row.update(build_ms=s['build_seconds'] * 1e3, rebuilds=s['rebuilds'], state_hash=s['state_hash'],
                   loadavg=d['load_average_1min']['before'])
        rows.append(row)
    rows.sort(key=lambda r: (r['round'], CASE_ORDER.index(r['case']), r['code'], r['threads']))
    return rows


def paired(rows, case, code, key='ms_per_step'):
    """Per round, the 1-thread over the 2-thread value of `key`, and the two series."""
    by = {(int(r['threads']), int(r['round'])): float(r[key]) for r in rows if r['case'] == case and r['code'] == code}
    rounds = sorted({k[1] for k in by if (1, k[1]) in by and (2, k[1]) in by})
    one, two = [by[(1, k)] for k in rounds], [by[(2, k)] for k in rounds]
    return [a / b if b > 0 else math.nan for a, b in zip(one, two)], one, two


def threads_table(path):
    rows = list(csv.DictReader(open(path)))
    codes = [c for c in ('polydem', 'before') if any(r['code'] == c for r in rows)]
    out = ['| scene | code | 1 thread ms/step: median [interval] | 2 threads ms/step: median [interval] | '
           'speedup per round: median [interval] | best of rounds: least 1 / least 2 | same state_hash |',
           '|---|---|---|---|---|---|---|']
    for case in CASE_ORDER:
        for code in codes:
            ratio, one, two = paired(rows, case, code)
            if not ratio:
                continue
            hashes = {r['state_hash'] for r in rows if r['case'] == case and r['code'] == code}
            (a, b), (c, d), (e, f) = interval(one), interval(two), interval(ratio)
            out.append(f"| {CASE_NAMES[case]} | {code} | {statistics.median(one):.3f} [{a:.3f}, {b:.3f}] | "
                       f"{statistics.median(two):.3f} [{c:.3f}, {d:.3f}] | {statistics.median(ratio):.2f} "
                       f"[{e:.2f}, {f:.2f}] | {min(one) / min(two):.2f} | {'yes' if len(hashes) == 1 else 'NO'} |")
    out += ['', '#### Per stage (polydem): ms per step, median of the rounds, and 2-thread speedup and parallel '
            'efficiency (speedup / 2)', '',
            '| scene | stage | 1 thread | 2 threads | speedup | efficiency |', '|---|---|---|---|---|---|']
    for case in CASE_ORDER:
        for st in STAGES + ('build',):
            key = f'{st}_ms'
            ratio, one, two = paired(rows, case, 'polydem', key)
            if not one or statistics.median(one) < 1e-3:
                continue
            if st == 'build':
                st = 'one list build'
            out.append(f"| {CASE_NAMES[case]} | {st} | {statistics.median(one):.3f} | {statistics.median(two):.3f} | "
                       f"{statistics.median(ratio):.2f} | {statistics.median(ratio) / 2:.2f} |")
    return out


def sizes_table(path):
    """Cost per particle-step against N (medians over the rounds), per stage, and the exponent a of
    time per step ~ N^a from a least-squares fit over the four sizes (log-log); a row per code
    (polydem, and `before` when the CSV has it)."""
    rows = list(csv.DictReader(open(path)))
    codes = [c for c in ('polydem', 'before') if any(r['code'] == c for r in rows)]
    out = ['| lambda | threads | code | ' + ' | '.join(f'{n}: ns per particle-step [interval]' for n, _ in SIZES) +
           ' | a (time ~ N^a) | contact ns, 20k → 1M | neighbor ns, 20k → 1M |', '|---|---|---|' + '---|' * (len(SIZES) + 3)]
    for lam in ('1', '8'):
        for t in ('1', '2'):
            for code in codes:
                cells, xs, ys, stage = [], [], [], {}
                for n, _ in SIZES:
                    rs = [r for r in rows if r['case'] == f'l{lam}_N{n}' and r['threads'] == t and r['code'] == code]
                    if not rs:
                        cells.append('not run')
                        continue
                    per = [float(r['ms_per_step']) * 1e6 / int(r['particles']) for r in rs]
                    (lo, hi), med = interval(per), statistics.median(per)
                    cells.append(f'{med:.1f} [{lo:.1f}, {hi:.1f}]')
                    xs.append(math.log(int(rs[0]['particles'])))
                    ys.append(math.log(statistics.median(float(r['ms_per_step']) for r in rs)))
                    for st in ('contact', 'neighbor'):
                        stage.setdefault(st, []).append(
                            statistics.median(float(r[f'{st}_ms']) * 1e6 / int(r['particles']) for r in rs))
                mx, my = statistics.mean(xs), statistics.mean(ys)
                a = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
                ends = {st: f'{v[0]:.1f} → {v[-1]:.1f}' for st, v in stage.items()}
                out.append(f"| {lam} | {t} | {code} | {' | '.join(cells)} | {a:.2f} | {ends['contact']} | "
                           f"{ends['neighbor']} |")
    return out


# A profile sample belongs to the innermost frame of its stack that names a stage (functions are
# inlined, but DWARF call graphs keep inlined frames); samples outside Simulation::advance are setup.
PROFILE_STAGES = [
    ('distance filter', 'polydem::contact::detect'),
    ('pair forces', 'polydem::contact::ContactStage::pair_forces'),
    ('incidence sort', 'polydem::contact::ContactStage::build_incidence'),
    ('gather + kick', 'polydem::contact::ContactStage::gather'),
    ('list build', 'polydem::sim::Simulation::rebuild_list'),
    ('displacement check', 'polydem::neighbor::rebuild::RebuildTracker::max_displacement'),
    ('rest of the step', 'polydem::sim::Simulation::advance'),
]


def profile_stacks(bench_json, text):
    """CSV rows of one profiled bench: each stage's samples, share of the step's, and that share of
    the bench's own time per step per particle."""
    s = json.load(open(bench_json))['strategies'][0]
    counts = {name: 0 for name, _ in PROFILE_STAGES}
    setup = 0
    frame = re.compile(r'^\s*[0-9a-f]+\s+(\S.*?)(\+0x[0-9a-f]+)?\s+\(')
    for sample in text.split('\n\n'):
        stage = None
        for line in sample.split('\n')[1:]:
            m = frame.match(line)
            if not m:
                continue
            name = m.group(1)
            stage = next((st for st, fn in PROFILE_STAGES if name == fn), None)
            if stage:
                break
        if stage:
            counts[stage] += 1
        elif sample.strip():
            setup += 1
    step = sum(counts.values())
    case = os.path.splitext(os.path.basename(bench_json))[0]
    ns = s['seconds_per_step'] * 1e9 / s['particles']
    rows = [{'case': case, 'particles': s['particles'], 'steps': s['steps'], 'stage': st, 'samples': c,
             'share': f'{c / step:.4f}', 'ns_per_particle_step': f'{c / step * ns:.2f}'} for st, c in counts.items()]
    rows.append({'case': case, 'particles': s['particles'], 'steps': s['steps'], 'stage': 'setup (not timed)',
                 'samples': setup, 'share': '', 'ns_per_particle_step': ''})
    return rows


def profile_table(path):
    """Stages against cases, and each stage's growth in ns per particle-step from 100k to 1M."""
    rows = [r for r in csv.DictReader(open(path)) if r['share']]
    cases = sorted({r['case'] for r in rows}, key=lambda c: (c.split('_')[0], int(c.split('_N')[1].rstrip('kM')) *
                                                             (1000 if c.endswith('M') else 1)))
    get = {(r['case'], r['stage']): float(r['ns_per_particle_step']) for r in rows}
    out = ['| stage | ' + ' | '.join(f'{c}: ns per particle-step' for c in cases) + ' | ' +
           ' | '.join(f'lambda {lam[1:]}: 1M − 100k' for lam in sorted({c.split("_")[0] for c in cases})) + ' |',
           '|---|' + '---|' * (len(cases) + len({c.split('_')[0] for c in cases}))]
    for st, _ in PROFILE_STAGES + [('step', None)]:
        val = (lambda c: sum(get[(c, s)] for s, _ in PROFILE_STAGES)) if st == 'step' else (lambda c: get[(c, st)])
        growth = [val(f'{lam}_N1M') - val(f'{lam}_N100k') for lam in sorted({c.split('_')[0] for c in cases})]
        out.append(f"| {st} | {' | '.join(f'{val(c):.1f}' for c in cases)} | {' | '.join(f'{g:+.1f}' for g in growth)} |")
    return out


def memory_table(path):
    """Per case: ns per particle-step of the row-major cell order (before), the Morton order (polydem)
    and Morton with transparent huge pages, medians and intervals over the rounds, and the per-round
    ratios of each to the one before it in that list."""
    rows = list(csv.DictReader(open(path)))
    codes = [c for c in ('before', 'polydem', 'hugepages') if any(r['code'] == c for r in rows)]
    names = {'before': 'row-major cell order', 'polydem': 'Morton order', 'hugepages': 'Morton + huge pages'}
    out = ['| case | ' + ' | '.join(f'{names[c]}: ns per particle-step [interval]' for c in codes) + ' | ' +
           ' | '.join(f'{names[b]} / {names[a]} per round [interval]' for a, b in zip(codes, codes[1:])) + ' | same state_hash |',
           '|---|' + '---|' * (2 * len(codes))]
    for case in [c for c in CASE_ORDER if any(r['case'] == c for r in rows)]:
        by = {(r['code'], int(r['round'])): r for r in rows if r['case'] == case}
        rounds = sorted({k for _, k in by})
        cells = []
        for c in codes:
            per = [float(by[(c, k)]['ms_per_step']) * 1e6 / int(by[(c, k)]['particles']) for k in rounds]
            lo, hi = interval(per)
            cells.append(f'{statistics.median(per):.1f} [{lo:.1f}, {hi:.1f}]')
        for a, b in zip(codes, codes[1:]):
            q = [float(by[(b, k)]['ms_per_step']) / float(by[(a, k)]['ms_per_step']) for k in rounds]
            lo, hi = interval(q)
            cells.append(f'{statistics.median(q):.3f} [{lo:.3f}, {hi:.3f}]')
        same = 'yes' if len({r['state_hash'] for r in by.values()}) == 1 else 'NO'
        out.append(f"| {case} | {' | '.join(cells)} | {same} |")
    return out


def peers_table(path):
    """Per cell and thread count: each code's best strategy or input by its best of the rounds (the
    target's measure), the median of that strategy's rounds, and polydem's best over LAMMPS's best."""
    rows = list(csv.DictReader(open(path)))
    cells = sorted({(int(r['threads']), r['N'], float(r['lam'])) for r in rows},
                   key=lambda c: (c[0], float(c[1].rstrip('kM')) * (1e3 if c[1].endswith('M') else 1), c[2]))
    out = ['| threads (LAMMPS ranks) | N | lambda | polydem best: strategy | ms/step, best [median] | '
           'LAMMPS best: input | ms/step, best [median] | polydem / LAMMPS, best of rounds | rounds |',
           '|---|---|---|---|---|---|---|---|---|']
    for t, n, lam in cells:
        best = {}
        for code in ('polydem', 'lammps'):
            runs = {}
            for r in rows:
                if (int(r['threads']), r['N'], float(r['lam'])) == (t, n, lam) and r['code'] == code:
                    runs.setdefault(r['strategy'], []).append(float(r['ms_per_step']))
            strat = min(runs, key=lambda k: min(runs[k]))
            best[code] = (strat, min(runs[strat]), statistics.median(runs[strat]), len(runs[strat]))
        (ps, pb, pm, pn), (ls, lb, lm, _) = best['polydem'], best['lammps']
        out.append(f"| {t} | {n} | {lam:g} | {ps} | {pb:.3f} [{pm:.3f}] | {ls} | {lb:.3f} [{lm:.3f}] | "
                   f"{pb / lb:.2f} | {pn} |")
    return out


def sizes_plot(sizes_path, profile_path):
    """sizes.png: ns per particle-step against N (medians over the rounds) per lambda, thread count
    and build; beside it the profile's stages stacked, 100k and 1M."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(sizes_path)))
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for lam, color in (('1', 'tab:blue'), ('8', 'tab:orange')):
        for t, mark in (('1', 'o'), ('2', 's')):
            for code, style in (('polydem', '-'), ('before', ':')):
                ns, ys = [], []
                for n, _ in SIZES:
                    rs = [r for r in rows if r['case'] == f'l{lam}_N{n}' and r['threads'] == t and r['code'] == code]
                    if rs:
                        ns.append(int(rs[0]['particles']))
                        ys.append(statistics.median(float(r['ms_per_step']) * 1e6 / int(r['particles']) for r in rs))
                if ns:
                    ax.plot(ns, ys, style, marker=mark, color=color, label=f'λ{lam}, {t} thread(s), {code}')
    ax.set_xscale('log')
    ax.set_xlabel('particles')
    ax.set_ylabel('ns per particle-step (median of rounds)')
    ax.set_title('mixing layer, multi-grid (sizes.csv)', fontsize=9)
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3)
    prof = [r for r in csv.DictReader(open(profile_path)) if r['share']]
    cases = [c for c in ('l1_N100k', 'l1_N1M', 'l8_N100k', 'l8_N1M') if any(r['case'] == c for r in prof)]
    bottom = [0.0] * len(cases)
    for st, _ in PROFILE_STAGES:
        v = [next(float(r['ns_per_particle_step']) for r in prof if r['case'] == c and r['stage'] == st) for c in cases]
        ax2.bar(range(len(cases)), v, bottom=bottom, label=st)
        bottom = [b + x for b, x in zip(bottom, v)]
    ax2.set_xticks(range(len(cases)), cases, fontsize=8)
    ax2.set_ylabel('ns per particle-step, 1 thread')
    ax2.set_title('where it goes (profile.csv, perf cpu-clock)', fontsize=9)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, 'sizes.png'), dpi=130)
    return 0


def threads_plot(path):
    """threads.png: the 2-thread speedup per scene (median and interval over rounds), now and before the team."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(path)))
    fig, ax = plt.subplots(figsize=(8, 4))
    cases = [c for c in CASE_ORDER if any(r['case'] == c for r in rows)]
    for k, (code, color) in enumerate((('before', 'tab:gray'), ('polydem', 'tab:blue'))):
        xs, meds, errs = [], [], [[], []]
        for i, case in enumerate(cases):
            ratio, _, _ = paired(rows, case, code)
            if not ratio:
                continue
            m, (lo, hi) = statistics.median(ratio), interval(ratio)
            xs.append(i + (k - 0.5) * 0.35)
            meds.append(m)
            errs[0].append(m - lo)
            errs[1].append(hi - m)
        if xs:
            label = 'before the team (rayon, 4de2cff)' if code == 'before' else 'persistent team'
            ax.bar(xs, meds, 0.35, yerr=errs, color=color, label=label, capsize=3)
    ax.axhline(1.8, color='k', ls=':', lw=0.8, label='target 1.8×')
    ax.axhline(1.0, color='k', lw=0.5)
    ax.set_xticks(range(len(cases)))
    ax.set_xticklabels([CASE_NAMES[c].replace(', ', '\n', 1) for c in cases], fontsize=7)
    ax.set_ylabel('2 threads over 1 (per round, median)')
    ax.legend(fontsize=7)
    ax.grid(axis='y', alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, 'threads.png'), dpi=130)
    return 0


def plot(path):
    """pressure.png: iterations and median solve time against cells, per preconditioner and threads."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(path)))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for kind, marker in (('dilu', 's'), ('multigrid', 'o')):
        for t, ls in (('1', '-'), ('2', '--')):
            rs = [r for r in rows if r['preconditioner'] == kind and r['threads'] == t]
            cells = sorted({int(r['cells']) for r in rs})
            its = [int(next(r for r in rs if int(r['cells']) == c)['iterations']) for c in cells]
            med = [statistics.median(float(r['solve_s']) for r in rs if int(r['cells']) == c) for c in cells]
            if t == '1':
                ax1.plot(cells, its, marker + '-', label=kind)
            ax2.plot(cells, med, marker + ls, label=f'{kind}, {t} thread{"s" if t != "1" else ""}')
    c = sorted({int(r['cells']) for r in rows})
    ref = statistics.median(float(r['solve_s']) for r in rows
                            if r['preconditioner'] == 'multigrid' and r['threads'] == '1' and int(r['cells']) == c[-1])
    ax2.plot(c, [ref * x / c[-1] for x in c], 'k:', lw=0.8, label='linear in cells')
    for ax, label in ((ax1, 'CG iterations to 1e-12 max |b|'), (ax2, 'solve seconds (median of 6)')):
        ax.set_xscale('log')
        ax.set_xlabel('cells (32³, 64³, 128³)')
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    ax2.set_yscale('log')
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, 'pressure.png'), dpi=130)
    return 0


# tables.md's sections, in the order of the CSVs on the command line
TABLES = [
    ('The pressure solve on cube beds (cargo bench --bench pressure)', cube_table),
    ('The narrow Goldschmidt bed from its step-252000 checkpoint, 1000 steps (multi-grid search)', bed_table),
    ('Strong scaling over threads (threads.sh)', threads_table),
    ('Cost per particle-step against N (threads.sh --sizes)', sizes_table),
    ('Where the cost per particle-step goes, 100k against 1M (profile.sh)', profile_table),
    ('Storage order and huge pages (threads.sh --memory)', memory_table),
    ('Against LAMMPS at its best settings (peers.sh)', peers_table),
]
# one table alone: --NAME-table CSV
ONE_TABLE = {'--threads-table': threads_table, '--sizes-table': sizes_table, '--profile-table': profile_table,
             '--memory-table': memory_table, '--peers-table': peers_table}


def main():
    a = sys.argv[1:]
    if a[:1] and a[0] in ONE_TABLE:
        print('\n'.join(ONE_TABLE[a[0]](a[1])))
        return 0
    if a[:1] == ['--plot']:
        return plot(a[1])
    if a[:1] == ['--sizes-plot']:
        return sizes_plot(a[1], a[2])
    if a[:1] == ['--threads-plot']:
        return threads_plot(a[1])
    if a[:1] == ['--profile-stacks']:
        rows = profile_stacks(a[1], sys.stdin.read())
        w = csv.DictWriter(sys.stdout, list(rows[0]), lineterminator='\n')
        w.writeheader()
        w.writerows(rows)
        return 0
    if a[:1] == ['--profile-csv']:
        rows = [r for f in sorted(glob.glob(a[1])) for r in csv.DictReader(open(f))]
        w = csv.DictWriter(sys.stdout, list(rows[0]), lineterminator='\n')
        w.writeheader()
        w.writerows(rows)
        return 0
    for flag, read in (('--threads', thread_rows), ('--bed', bed_rows)):
        if a[:1] == [flag]:
            rows = read(a[1])
            with open(a[a.index(flag + '-csv') + 1], 'w', newline='') as f:
                w = csv.DictWriter(f, list(rows[0]))
                w.writeheader()
                w.writerows(rows)
            return 0
    if a[:1] == ['--check']:
        committed = {(r['grid'], r['preconditioner'], r['threads']): r['iterations']
                     for r in csv.DictReader(open(os.path.join(HERE, 'pressure.csv')))}
        bad = 0
        for r in csv.DictReader(open(a[1])):
            key = (r['grid'], r['preconditioner'], r['threads'])
            if committed.get(key) != r['iterations']:
                print(f"{key}: {r['iterations']} iterations, the committed run took {committed.get(key)}")
                bad += 1
        print('quick check:', 'FAILED' if bad else 'every iteration count as committed')
        return 1 if bad else 0
    print('# papers/scaling tables (analyze.py; do not edit)')
    for (title, table), path in zip(TABLES, a):
        print(f'\n## {title}\n')
        print('\n'.join(table(path)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
