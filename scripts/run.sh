#!/usr/bin/env bash
# The main job on its default input: the default optimization study
# (studies/case3_water_balance.toml: balance area A and force point Y of the
# Case 3 water pump for low gap power loss and a uniform gap at two operating
# conditions; Pareto front in out/case3_water_balance/), preceded by the
# geometry picture and one full what-if evaluation of the Case 1B pump at
# 100 bar, 1000 rpm (out/case1b/). A stopped run continues where it was
# (the study resumes from its evaluation log).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/egmopt geometry designs/case1b.toml --angle 0 --out out/case1b/geometry
./build/egmopt evaluate designs/case1b.toml --op pressure_bar=100,speed_rpm=1000 --out out/case1b/evaluate
resume=()
if [ -s out/case3_water_balance/evaluations.jsonl ]; then resume=(--resume); fi
./build/egmopt optimize studies/case3_water_balance.toml "${resume[@]}"
