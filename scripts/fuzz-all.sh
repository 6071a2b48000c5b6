#!/bin/bash
# Every fuzz target for SECONDS each (default 300), two at a time, each seeded with the shipped
# fixtures of its format and the inputs it once crashed on (fuzz/regressions/<target>/); prints
# one line per target: executions, corpus size, peak memory, and whether it found a crash (the
# input is then in fuzz/artifacts/<target>/, to be added to fuzz/regressions/ once fixed).
# Needs cargo-fuzz (`cargo install cargo-fuzz`) and builds with RUSTC_BOOTSTRAP=1 on stable.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
seconds=${1:-300}
jobs=${FUZZ_JOBS:-2}
fixtures=${HRC_FIXTURES:-../../shared/fixtures}
export RUSTC_BOOTSTRAP=1
# No sanitizer: libFuzzer's own RSS limit (2 GB) catches an allocation from a number in the
# input, and the build is the dependency tree once, not once more with ASan.
build_flags=(--sanitizer none --release --debug-assertions)
targets=$(cargo fuzz list)
cargo fuzz build "${build_flags[@]}" >/dev/null
seed() {
    local t=$1 dir=corpus/$1
    mkdir -p "$dir"
    local a=$fixtures/annotations
    case $t in
        native_csv) cp ../annotations/campaign.csv ../annotations/workers.csv "$dir"/ ;;
        boris_project) cp "$a"/boris/*.boris "$dir"/ ;;
        boris_tabular) cp "$a"/boris/*tabular*.tsv "$dir"/ ;;
        boris_aggregated) cp "$a"/boris/*aggregated*.tsv "$dir"/ ;;
        elan) cp "$a"/elan/*.eaf "$dir"/ ;;
        cvat) cp "$a"/cvat/*.xml "$dir"/ ;;
        label_studio) cp "$a"/label_studio/*.json "$dir"/ ;;
        via3) cp "$a"/via/*.json "$dir"/ ;;
        activitynet_json) cp "$a"/activitynet_thumos/*.json "$dir"/ ;;
        thumos_text) cp "$a"/activitynet_thumos/*.txt "$dir"/ ;;
        detect) find "$a" -type f ! -name '*.md' -exec cp {} "$dir"/ \; ;;
        fjs) cp "$fixtures"/fjsp/*.fjs "$dir"/ ;;
    esac 2>/dev/null || true
    [ -d "regressions/$t" ] && cp regressions/"$t"/* "$dir"/ 2>/dev/null || true
}
run() {
    local t=$1 log=run/$1.log
    seed "$t"
    local rc=0
    /usr/bin/time -f "%M" -o "run/$t.rss" cargo fuzz run "${build_flags[@]}" "$t" "corpus/$t" -- \
        -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2048 >"$log" 2>&1 || rc=$?
    local execs corpus
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
    corpus=$(find "corpus/$t" -type f | wc -l)
    if [ "$rc" -eq 0 ]; then verdict="no crash"; else verdict="CRASH (rc $rc, see $log)"; fi
    printf '%-18s %12s executions in %s s, corpus %5s, peak %6s KB: %s\n' \
        "$t" "$execs" "$seconds" "$corpus" "$(tail -1 "run/$t.rss")" "$verdict"
    return "$rc"
}
mkdir -p run
export -f run seed
export seconds fixtures
export build_flags_str="${build_flags[*]}"
status=0
printf '%s\n' $targets | xargs -P "$jobs" -I{} bash -c 'build_flags=($build_flags_str); run {}' || status=$?
exit "$status"
