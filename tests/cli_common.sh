# Sourced by the shell tests, which ctest runs as `bash TEST.sh MCNR SOURCE_DIR`: the
# executable, the source tree, a temporary folder removed on exit, and the failure flag.
set -u
mcnr=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
