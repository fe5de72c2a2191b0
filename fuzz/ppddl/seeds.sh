#!/bin/sh
# Seeds for the AFL++ target: each fixture's domain and problem as one input.
set -eu
cd "$(dirname "$0")"
F=../../fixtures/ppddl
mkdir -p in
for d in elevators ex-blocksworld search-and-rescue tireworld; do
    cat "$F/$d/domain.pddl" "$F/$d"/p*.pddl > "in/$d.pddl"
done
cp "$F/triangle-tireworld/p01.pddl" in/triangle-tireworld.pddl
