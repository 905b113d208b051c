"""Prints what a dgtrain run's config.json says it trained on, on one line:
envs E1 E2 ... ; datasets FOLDER1 FOLDER2 ... ; single DATASET-KEY-PRESENT"""
import json
import sys

cfg = json.load(open(sys.argv[1]))
print("envs", *cfg["envs"], "; datasets", *[p.rstrip("/").split("/")[-1] for p in cfg["datasets"]],
      "; single", "dataset" in cfg)
