#!/usr/bin/env python3
"""Fill unfinished entries of a Qt .ts file from a {source: translation} JSON map.

Usage: scripts/fill_ts.py FILE.ts MAP.json   (used when a few strings change; the bulk of the
translations is edited in the .ts files themselves)."""
import json
import sys
import xml.etree.ElementTree as ET

ts_path, map_path = sys.argv[1], sys.argv[2]
mapping = json.load(open(map_path, encoding="utf-8"))
tree = ET.parse(ts_path)
filled = 0
for msg in tree.getroot().iter("message"):
    src = msg.findtext("source")
    tr = msg.find("translation")
    if tr is not None and tr.get("type") == "unfinished" and src in mapping:
        tr.text = mapping[src]
        del tr.attrib["type"]
        filled += 1
with open(ts_path, "wb") as f:
    f.write(b'<?xml version="1.0" encoding="utf-8"?>\n<!DOCTYPE TS>\n')
    tree.write(f, encoding="utf-8", xml_declaration=False)
print(f"{ts_path}: filled {filled}")
