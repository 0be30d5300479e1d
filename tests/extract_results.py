"""Extracts the compared results of a scene run into the stored-output format.

usage: extract_results.py OUTPUT_DIR REFERENCE_FILE

The first line of REFERENCE_FILE names what to extract: '# columns: FILE col1
col2 ...' takes those columns of that CSV (statistics.csv or forces.csv),
every row; '# summary: key1 key2' takes those keys of summary.json. Without
a reference yet, pass the header line on stdin via the environment variable
PFEM_CUT_HEADER (several header lines separated by '|'). Prints each header
line, then its values.
"""
import csv
import json
import os
import sys

out_dir, reference = sys.argv[1], sys.argv[2]
if os.path.exists(reference):
    header_lines = [l for l in open(reference) if l.startswith("#")]
else:
    header_lines = [h.strip() + "\n" for h in os.environ["PFEM_CUT_HEADER"].split("|")]
for header in header_lines:
    kind, _, rest = header[1:].partition(":")
    fields = rest.split()
    print(header.rstrip())
    if kind.strip() == "columns":
        rows = list(csv.DictReader(open(os.path.join(out_dir, fields[0]))))
        for r in rows:
            print(" ".join(r[c] for c in fields[1:]))
    elif kind.strip() == "summary":
        s = json.load(open(os.path.join(out_dir, "summary.json")))
        for k in fields:
            print(k, s[k])
    else:
        sys.exit("unknown header " + header)
