#!/usr/bin/env bash
# run.sh CMD [ARG...]: runs one test command of the AddressSanitizer build (FLOCKMAP_SANITIZE=
# address: ASan, LeakSanitizer and UBSan; every process it starts, children of children
# included, inherits the options) and fails it if any of those processes reported anything,
# even one whose exit the test expects to be an error (a process refusing bad input, an agent
# the test kills). Each report is printed. Otherwise exits with CMD's status.
set -u
reports=$(mktemp -d)
trap 'rm -rf "$reports"' EXIT
here=$(cd "$(dirname "$0")" && pwd)
# A report goes to a file of its own (asan.PID, ubsan.PID) rather than to a log the test may
# throw away, and the process stops with exit 66 (UBSan aborts: -fno-sanitize-recover).
# new_delete_type_mismatch=0: Fast DDS 2.9.1 (Debian's libfastrtps, not instrumented) deletes
# the statistics part of every DataWriter it destroys (StatisticsWriterImpl's members, 88
# bytes) through a base class of 56 bytes; every DDS process reports it when its participant
# goes (destroy_participant), and gcc 12's ASan has no suppression for this kind of report.
# What this costs: a delete through a base without a virtual destructor in flockmap's own code
# goes unreported too (gcc's -Wdelete-non-virtual-dtor, in -Wall, catches the polymorphic case
# at compile time). Leaks: tests/asan/lsan.supp.
export ASAN_OPTIONS="exitcode=66 log_path=$reports/asan detect_leaks=1 abort_on_error=0 \
detect_stack_use_after_return=1 check_initialization_order=1 strict_init_order=1 \
new_delete_type_mismatch=0 ${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1 print_stacktrace=1 log_path=$reports/ubsan \
${UBSAN_OPTIONS:-}"
export LSAN_OPTIONS="exitcode=66 suppressions=$here/lsan.supp print_suppressions=0 \
${LSAN_OPTIONS:-}"
"$@"
rc=$?
source "$here/../sanitizer_reports.sh"
sanitizer_verdict "AddressSanitizer/UBSan" $rc "$reports"/asan.* "$reports"/ubsan.*
