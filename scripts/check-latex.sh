#!/usr/bin/env bash
# Compiles every .tex avdet wrote under a folder, as a paper would include it:
#   scripts/check-latex.sh OUT_DIR [PNG_DIR]
# - a table (a booktabs tabular) inside a two-column IEEEtran-sized table*
#   (\textwidth 516 pt, two columns): fails when it is wider than the page;
# - a plot (a pgfplots tikzpicture) in a column of 252 pt: fails when it
#   does not compile.
# With PNG_DIR, each page is also rendered there (pdftoppm) to be looked at.
# Exit status: 0 all compiled and fit, 1 one did not, 77 no pdflatex here
# (Debian: texlive-latex-recommended texlive-pictures poppler-utils).
set -euo pipefail
out=$1
png=${2:-}
command -v pdflatex > /dev/null || { echo "check-latex: no pdflatex (install texlive-latex-recommended texlive-pictures)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
n=0
while IFS= read -r -d '' tex; do
  n=$((n + 1))
  name=$(printf '%s' "${tex#"$out"/}" | tr '/+' '__')
  name=${name%.tex}
  page=1
  if grep -q '\\begin{tabular}' "$tex"; then
    page=2  # a table* floats to the top of the next page
    cat > "$work/$name.tex" <<EOF
\documentclass[twocolumn]{article}
\usepackage[paperwidth=8.5in,paperheight=11in,textwidth=516pt,columnsep=12pt]{geometry}
\usepackage{booktabs,array}
\newsavebox\avdettable
\begin{document}
\begin{table*}
\sbox\avdettable{\input{$tex}}
\typeout{AVDET-WIDTH \the\wd\avdettable\space of \the\textwidth}
\ifdim\wd\avdettable>\textwidth \errmessage{table wider than the two-column page}\fi
\usebox\avdettable
\end{table*}
\mbox{}
\end{document}
EOF
  else
    cat > "$work/$name.tex" <<EOF
\documentclass[twocolumn]{article}
\usepackage[paperwidth=8.5in,paperheight=11in,textwidth=516pt,columnsep=12pt]{geometry}
\usepackage{pgfplots}
\pgfplotsset{compat=1.16}
\begin{document}
\input{$tex}
\end{document}
EOF
  fi
  if ! (cd "$work" && pdflatex -interaction=nonstopmode -halt-on-error "$name.tex" > "$name.out" 2>&1); then
    echo "check-latex: $tex does not compile:"
    grep -E '^!|AVDET-WIDTH' -A3 "$work/$name.out" | head -n 12
    status=1
    continue
  fi
  width=$(grep -o 'AVDET-WIDTH.*' "$work/$name.log" | head -n 1 || true)
  echo "check-latex: $tex compiles${width:+ (${width#AVDET-WIDTH })}"
  if [ -n "$png" ]; then
    mkdir -p "$png"
    pdftoppm -png -r 110 -f "$page" -l "$page" -singlefile "$work/$name.pdf" "$png/$name"
  fi
done < <(find "$out" -name '*.tex' -print0 | sort -z)
[ $n -gt 0 ] || { echo "check-latex: no .tex under $out"; exit 1; }
exit $status
