#!/bin/bash
# alt.sh N binA binB: alternates fixedloop builds, prints min per case per binary
N=$1; A=$2; B=$3
for i in $(seq $N); do
  $A | awk -v t=A '{print t, NR, $(NF-1)}'
  $B | awk -v t=B '{print t, NR, $(NF-1)}'
done | awk '{k=$1" case"$2; if(!(k in m) || $3<m[k]) m[k]=$3; s[k]=s[k]" "$3} END {for (k in m) print k, "min", m[k], "all", s[k]}' | sort
