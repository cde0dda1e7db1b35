# Sourced, not run: the preamble of the scripts that drive the tools of a build tree
# (scripts/calibration-figures.sh, scripts/online-figures.sh, tools/mc/detector-rows.sh).
# It moves into the repository's root, so the scripts name files as the docs do; parses their
# options; and builds the tools they run when the build tree lacks them.
#
#   source "$(dirname "$0")/tool-preamble.sh"
#   build_dir=build trials=4000                                       # the defaults
#   parse_options detector-rows.sh "--build-dir build_dir DIR" "--trials trials N" -- "$@"
#   require_tools "$build_dir" tools/mc/rimu-mc                       # builds rimu-mc if missing

cd "$(dirname "${BASH_SOURCE[0]}")/.."

# parse_options SCRIPT "OPTION VARIABLE METAVAR"... -- ARGUMENT...
# Each OPTION's value into its VARIABLE. An unknown argument, or an option without a value,
# exits 2 with a line naming it and the options SCRIPT takes.
parse_options() {
  local script=$1
  shift
  local -A variable_of=() metavar_of=()
  local usage="" option variable metavar
  while (($#)) && [[ $1 != -- ]]; do
    read -r option variable metavar <<<"$1"
    variable_of[$option]=$variable
    metavar_of[$option]=$metavar
    usage+=${usage:+, }"$option $metavar"
    shift
  done
  shift
  while (($#)); do
    if [[ -z ${variable_of[$1]+set} ]]; then
      echo "$script: unknown argument '$1' ($usage)" >&2
      exit 2
    fi
    if (($# < 2)) || [[ -z $2 ]]; then
      echo "$script: $1 needs $(metavar_meaning "${metavar_of[$1]}")" >&2
      exit 2
    fi
    printf -v "${variable_of[$1]}" '%s' "$2"
    shift 2
  done
}

metavar_meaning() {
  case "$1" in
    DIR) echo "a directory" ;;
    N) echo "a number" ;;
    *) echo "a value ($1)" ;;
  esac
}

# require_tools BUILD_DIR PATH...
# The tools at PATH (relative to BUILD_DIR; each the target of its file name), built when any
# is missing, BUILD_DIR configured first (Ninja, Release) when it is no build tree yet.
require_tools() {
  local build_dir=$1
  shift
  local path missing=0 targets=()
  for path in "$@"; do
    targets+=("${path##*/}")
    [[ -x $build_dir/$path ]] || missing=1
  done
  ((missing)) || return 0
  [[ -f $build_dir/build.ninja ]] || cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build_dir" --target "${targets[@]}"
}
