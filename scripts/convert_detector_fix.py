"""Helper of scripts/convert_detector.sh (runs inside its throwaway tensorflow venv).

``fix-json MODEL.json``: add the attributes TensorFlow 2.21 expects but the TFJS graph lacks
(``TArgs`` on ``_FusedConv2D``, ``Tk``/``index_type`` on ``TopKV2``).
``convert ARGS...``: run ``tf2onnx.convert`` with ``numpy.product`` restored (gone in numpy 2).
"""
from __future__ import annotations

import json
import runpy
import sys


def fix_json(path: str) -> None:
    with open(path, encoding="utf-8") as f:
        model = json.load(f)
    nodes = model["modelTopology"]["node"]
    fixed = 0
    for node in nodes:
        attr = node.setdefault("attr", {})
        if node.get("op") == "_FusedConv2D" and "TArgs" not in attr:
            num_args = int(attr.get("num_args", {}).get("i", len(node.get("input", [])) - 2))
            dtype = attr.get("T", {}).get("type", "DT_FLOAT")
            attr["TArgs"] = {"list": {"type": [dtype] * num_args}}
            fixed += 1
        elif node.get("op") == "TopKV2":
            attr.setdefault("Tk", {"type": "DT_INT32"})
            attr.setdefault("index_type", {"type": "DT_INT32"})
            fixed += 1
    with open(path, "w", encoding="utf-8") as f:
        json.dump(model, f)
    print(f"convert_detector_fix: {fixed} nodes given missing attributes", file=sys.stderr)


def convert(args: list[str]) -> None:
    import numpy as np

    if not hasattr(np, "product"):
        np.product = np.prod  # tf2onnx 1.17 still calls np.product
    sys.argv = ["tf2onnx.convert", *args]
    runpy.run_module("tf2onnx.convert", run_name="__main__")


def main() -> int:
    if len(sys.argv) < 2 or sys.argv[1] not in {"fix-json", "convert"}:
        print("usage: convert_detector_fix.py fix-json MODEL.json | convert TF2ONNX-ARGS...", file=sys.stderr)
        return 2
    if sys.argv[1] == "fix-json":
        fix_json(sys.argv[2])
    else:
        convert(sys.argv[2:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
