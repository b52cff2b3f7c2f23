#!/usr/bin/env bash
# Installs the build into a fresh prefix, builds a project of its own against it with
# find_package(tacc), and runs both the consumer and the installed tools from the prefix:
#   tests/install/install_test.sh BUILD_DIR SOURCE_DIR [PYTHON PYTHON_DIR]
# Checks: the prefix holds the tools, libraries, headers (generated ones too), the CMake package and
# the data files; the consumer runs an in-process episode of the installed SAR scenario with the
# installed policy to convergence; the installed tacc_launch, started outside any source tree, runs
# a mixed episode (one tacc_agent process over DDS) with the DDS profiles of <prefix>/share/tacc.
# With PYTHON and PYTHON_DIR (the package's folder under the prefix): PYTHON imports tacc from
# <prefix>/PYTHON_DIR, outside the source and build trees, and drives an episode with the
# installed policy.
set -euo pipefail
build="$1"
src="$2"
python="${3:-}"
python_dir="${4:-}"
work="$(mktemp -d /tmp/tacc-install-test.XXXXXX)"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

cmake --install "$build" --prefix "$prefix" >/dev/null
for f in bin/tacc_launch bin/tacc_agent bin/tacc_channel share/tacc/dds/tacc_profiles.xml \
         share/tacc/dds/tacc_qos.xml share/tacc/scenarios/sar_10uav_20tasks.json \
         share/tacc/policies/sar_10uav_20tasks.pb lib/cmake/tacc/taccConfig.cmake \
         include/agent/scenario/scenario.hpp include/idl/scenario.pb.h include/idl/dds/tacc_dds.h; do
  [ -e "$prefix/$f" ] || { echo "install_test: $f missing from the install prefix" >&2; exit 1; }
done

cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer" -j 2 >/dev/null
scenario="$prefix/share/tacc/scenarios/sar_10uav_20tasks.json"
policy="$prefix/share/tacc/policies/sar_10uav_20tasks.pb"
out=$("$work/consumer/tacc_consumer" "$scenario" "$policy")
echo "consumer: $out"
case "$out" in
  frames=*" converged=1 "*) ;;
  *) echo "install_test: the consumer's episode did not converge: $out" >&2; exit 1 ;;
esac

# The installed launcher, run from elsewhere, with the source tree out of reach of its paths.
if ! (cd "$work" && "$prefix/bin/tacc_launch" --scenario "$scenario" --out "$work/run" \
  --nodes mixed:1 --seed 2 --quiet); then
  # The run's logs go with the temporary directory: show them first.
  for log in "$work"/run/logs/*; do
    [ -f "$log" ] && { echo "--- $log" >&2; tail -n 40 "$log" >&2; }
  done
  echo "install_test: the installed tacc_launch run failed" >&2
  exit 1
fi
grep -q '"converged": true' "$work/run/summary.json" ||
  { echo "install_test: the installed tacc_launch run did not converge" >&2; exit 1; }
if [ -n "$python" ]; then
  [ -e "$prefix/$python_dir/tacc/__init__.py" ] ||
    { echo "install_test: $python_dir/tacc missing from the install prefix" >&2; exit 1; }
  out=$(cd "$work" && PYTHONPATH="$prefix/$python_dir" PYTHONDONTWRITEBYTECODE=1 "$python" -c '
import sys, tacc
assert tacc.__file__.startswith(sys.argv[1]), tacc.__file__
policy = tacc.read_policy(sys.argv[3])
env = tacc.ParallelEnv(sys.argv[2], seed=2)
obs, _ = env.reset()
while env.agents:
    obs = env.step({a: policy.decide(o) for a, o in obs.items()})[0]
f = env.episode_figures()
print("python: frames=%d converged=%d" % (f["frames"], f["converged"]))
' "$prefix" "$scenario" "$policy")
  echo "$out"
  case "$out" in
    *"converged=1"*) ;;
    *) echo "install_test: the installed Python package did not run a converging episode" >&2
       exit 1 ;;
  esac
fi
echo "install_test: ok"
