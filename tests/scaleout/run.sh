#!/usr/bin/env bash
# The scale-out tests that need a built ddpnav and system tools (called from scripts/test.sh):
# GNU parallel over --sshloginfile, and scripts/slurm on a private one-node Slurm cluster.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ddpnav="${1:-$here/../../build/ddpnav}"
"$here/parallel_hosts_test.sh" "$ddpnav"
"$here/slurm_test.sh" "$ddpnav"
