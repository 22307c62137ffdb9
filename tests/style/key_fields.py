#!/usr/bin/env python3
"""Every configuration key lands in a field named as the key's last part (issue 28 item 3).

Reads the key tables (common/config/keys_*.cpp) and checks each key whose entry returns a field
(`"plant.initial_state.x1", [](Experiment& x) -> double& { return x.plant.initial_state.x1; }`, or
the gateway's PAM_G(field)): the field's last name must be the key's last part (a gateway key's
parts after `gateway.` joined by '_': gateway.homing.kp -> homing_kp). Which struct holds the field
follows the section, or the paper's struct where the key belongs to one (common/config/experiment.hpp
says which). Fails listing each key that does not, and when fewer keys than expected are found (the
pattern no longer matches the tables).
"""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parents[2]
text = "".join(p.read_text() for p in sorted((root / "common/config").glob("keys_*.cpp")))
bad, n = [], 0
for m in re.finditer(r'"([A-Za-z0-9_.]+)",\s*\[\]\(Experiment& x\)\s*->\s*[A-Za-z:<>]+&\s*\{\s*return x\.([A-Za-z0-9_.]+);',
                     text):
    key, field = m.group(1), m.group(2)
    n += 1
    if key.split(".")[-1] != field.split(".")[-1]:
        bad.append(f"{key} -> Experiment::{field}")
for m in re.finditer(r'\("(gateway\.[a-z0-9_.]+)",\s*PAM_G\(([a-z0-9_]+)\)', text):
    key, field = m.group(1), m.group(2)
    n += 1
    if key[len("gateway."):].replace(".", "_") != field:
        bad.append(f"{key} -> Experiment::gateway.{field}")
if n < 90:
    print(f"key_fields: only {n} keys found in common/config/keys_*.cpp: has the tables' form changed?")
    sys.exit(1)
for b in bad:
    print(f"key_fields: {b}: the field is not named as the key")
print(f"key_fields: {n} keys, {len(bad)} whose field is named otherwise")
sys.exit(1 if bad else 0)
