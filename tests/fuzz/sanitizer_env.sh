# Sanitizer settings for the ASan/UBSan build (VOICEFACE_SANITIZE / VOICEFACE_FUZZ), sourced
# by run.sh and ci.sh; source it too before running tests of that build by hand. A variable
# already set in the environment is left as it is. README.md, "Suppressions", says why.
: "${UBSAN_OPTIONS:=print_stacktrace=1}"
export UBSAN_OPTIONS
# Leaks inside third-party decoders are not ours to fix (lsan.supp says which and why).
: "${LSAN_OPTIONS:=suppressions=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/lsan.supp:print_suppressions=0}"
export LSAN_OPTIONS
