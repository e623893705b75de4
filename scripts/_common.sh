# Sourced by the reproduce_*.sh scripts: what they share.

# refuse an OUT whose dataset folders already hold runs (each run directory holds one run)
refuse_used_out() {     # refuse_used_out OUT DATASET...
  local out=$1 data
  shift
  for data in "$@"; do
    if [ -e "$out/$data" ]; then
      echo "$out/$data already holds runs; choose another OUT (each run directory holds one run)" >&2
      exit 2
    fi
  done
}
