#!/usr/bin/env bash
# run.sh SUPPRESSIONS CMD [ARG...]: runs one test command of the ThreadSanitizer build (every
# process it starts, children of children included, inherits TSAN_OPTIONS) and fails it if any
# of those processes reported anything, even one whose death the test would tolerate (a lost
# agent, for instance). Each report is printed. Otherwise exits with CMD's status.
set -u
supp=$1
shift
reports=$(mktemp -d)
trap 'rm -rf "$reports"' EXIT
# halt_on_error: a process stops at its first report, with exitcode; log_path: the report goes
# to a file of its own (tsan.PID) rather than to a log the test may throw away.
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 suppressions=$supp log_path=$reports/tsan \
second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
"$@"
rc=$?
source "$(cd "$(dirname "$0")" && pwd)/../sanitizer_reports.sh"
sanitizer_verdict "ThreadSanitizer" $rc "$reports"/tsan.*
