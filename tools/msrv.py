# Print the highest rust-version declared by any dependency in Cargo.lock (registry sources).
# Reads each package's Cargo.toml from ~/.cargo/registry/src (run `cargo fetch` first). Usage: python3 tools/msrv.py [Cargo.lock]
import re, glob, os, sys, tomllib
lock = tomllib.load(open(sys.argv[1] if len(sys.argv) > 1 else 'Cargo.lock', 'rb'))
src = glob.glob(os.path.expanduser('~/.cargo/registry/src/*'))
rows = []
for p in lock['package']:
    if 'source' not in p: continue
    for s in src:
        m = os.path.join(s, f"{p['name']}-{p['version']}", 'Cargo.toml')
        if os.path.exists(m):
            t = tomllib.load(open(m, 'rb'))
            rv = t.get('package', {}).get('rust-version')
            if isinstance(rv, dict): rv = None
            rows.append((tuple(int(x) for x in rv.split('.')) if rv else (0,), p['name'], p['version'], rv))
            break
rows.sort(reverse=True)
for r in rows[:15]: print(r[1], r[2], r[3])
