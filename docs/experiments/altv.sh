#!/bin/bash
# altv.sh N BIN v1 v2 ...: alternates VARIANT runs of one binary; min per case
N=$1; B=$2; shift 2
for i in $(seq $N); do for v in "$@"; do VARIANT=$v $B 2>/dev/null | awk -v t=$v '{print t, NR, $(NF-1)}'; done; done | awk '{k=$1" case"$2; if(!(k in m) || $3<m[k]) m[k]=$3} END {for (k in m) print k, "min", m[k]}' | sort
