#!/bin/bash
# The generated code of the engine's vector loops (docs/build.md), read from the static
# library's disassembly:
#  - every kernel block (advance_block) that calls log, exp or expm1 calls only libmvec's
#    vector variants (_ZGV...), never the scalar function;
#  - the statistics' vector pass (sample_chunk) divides in packed doubles.
# A loop GCC could not vectorise compiles and runs, only slower (or, for the kernel, in
# other bits than its padded last block): this is what catches it, on any instruction set
# with AVX. The portable build (x86-64-v2) is not vectorised by GCC 12: skipped (77).
set -euo pipefail
library=$1
arch=$2
if [[ $arch != native ]]; then
    echo "skipped: the $arch build's kernels are scalar by design (docs/build.md)"
    exit 77
fi
objdump -dr --no-show-raw-insn "$library" | awk '
    /^[0-9a-f]+ <.*>:$/ {
        name = $2
        kernel = index(name, "advance_block") > 0
        sample = index(name, "sample_chunk") > 0
        if (kernel) kernels++
        next
    }
    kernel && /R_X86_64_PLT32/ {
        target = $NF
        sub(/-0x4$/, "", target)
        if (target ~ /^_ZGV[a-z]N[0-9]+v_(log|exp|expm1)$/) vector[name]++
        else if (target ~ /^(log|exp|expm1)$/) scalar[name]++
    }
    sample && /vdivpd/ && /[yz]mm/ { packed_division++ }
    END {
        for (f in scalar)
            if (++bad <= 3) printf "scalar math in a kernel block: %s (%d calls)\n", f, scalar[f]
        n = 0
        for (f in vector) n++
        printf "%d kernel blocks, %d of them calling vector math, %d calling scalar math\n", \
               kernels, n, bad + 0
        if (kernels == 0) { print "no kernel block found"; exit 1 }
        if (n == 0) { print "no kernel block calls the vector log"; exit 1 }
        if (packed_division == 0) {
            print "sample_chunk has no packed division: its vector pass runs scalar"
            exit 1
        }
        printf "sample_chunk: %d packed divisions\n", packed_division
        exit bad > 0
    }'
