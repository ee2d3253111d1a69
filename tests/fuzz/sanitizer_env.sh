# Sanitizer settings for the ASan/UBSan build (VOICEFACE_SANITIZE / VOICEFACE_FUZZ), sourced
# by run.sh and ci.sh; source it too before running tests of that build by hand. A variable
# already set in the environment is left as it is. README.md, "Suppressions", says why.
: "${UBSAN_OPTIONS:=print_stacktrace=1}"
export UBSAN_OPTIONS
