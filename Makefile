# Set-up, tests and the book. Run from the repository root.
PYTHON ?= python3
TEX_PACKAGES = texlive-latex-recommended texlive-latex-extra texlive-fonts-recommended \
               texlive-xetex latexmk fonts-freefont-otf xindy poppler-utils

# One BLAS thread: the chapters' 15 x 15 algebra gains nothing from more, and on 2 cores the
# idle threads' spinning slows every small call (measured: nbval 58 s -> 53 s, CPU 63 s -> 46 s).
SERIAL_BLAS = OPENBLAS_NUM_THREADS=1
JB = $(SERIAL_BLAS) jupyter-book build --all -W -n --keep-going
# The HTML build executes every chapter into Jupyter Book's cache, which the PDF build then
# reads. The cache is keyed on the chapters' code only: make book empties it first, and make
# pdf rebuilds the HTML (executing afresh) when anything the chapters run on is newer.
EXECUTED = _build/.jupyter_cache/executed
BOOK_INPUTS = $(wildcard monorail_model/*.py monorail_model/*/*.py data/*.yaml data/*/*.yaml book/*) _config.yml _toc.yml

.PHONY: setup setup-tex test test-package test-book warm book pdf refresh bench clean

setup:                      ## pip requirements, the package (editable) and MathJax
	$(PYTHON) -m pip install -r environment.txt
	$(PYTHON) -m pip install -e .
	npm install --no-audit --no-fund
	$(PYTHON) -c "import matplotlib.pyplot"   # build the font cache before any notebook runs

setup-tex:                  ## TeX Live for the PDF (Debian, as root)
	apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $(TEX_PACKAGES)

test: test-package test-book

test-package:
	$(SERIAL_BLAS) $(PYTHON) -m pytest tests/ --durations=10

# The chapters on BOOK_WORKERS processes (pytest-xdist), each chapter whole on one of them in
# its own kernel: nbval's check is the same as the bare, serial `pytest --nbval book/`.
BOOK_WORKERS ?= 2
NBVAL = $(SERIAL_BLAS) $(PYTHON) -m pytest --nbval book/ -n $(BOOK_WORKERS) --dist loadfile

test-book: warm             ## re-execute every chapter and compare with its stored outputs
	$(NBVAL) --durations=10

warm:                       ## fill the derivation and compiled-kernel caches (10-15 s on a fresh machine)
	$(PYTHON) -c "from monorail_model.reporting.benchmark import warm; print('caches:', warm())"

# MathJax 3 served with the book (not from a CDN): the TeX-to-CHTML component, its fonts and
# the extensions it loads on demand. Kept out of _static/, whose scripts Jupyter Book adds to
# every page.
_assets/mathjax/tex-chtml.js: node_modules/mathjax/es5/tex-chtml.js
	rm -rf _assets/mathjax && mkdir -p _assets/mathjax/output
	cp node_modules/mathjax/es5/tex-chtml.js _assets/mathjax/
	cp -r node_modules/mathjax/es5/input node_modules/mathjax/es5/a11y node_modules/mathjax/es5/ui \
	      node_modules/mathjax/es5/sre _assets/mathjax/
	cp -r node_modules/mathjax/es5/output/chtml _assets/mathjax/output/

node_modules/mathjax/es5/tex-chtml.js:
	npm install --no-audit --no-fund

book: _assets/mathjax/tex-chtml.js warm   ## HTML into _build/html, every chapter executed afresh
	rm -rf _build/.jupyter_cache
	$(JB) .
	touch $(EXECUTED)

$(EXECUTED): $(BOOK_INPUTS)
	$(MAKE) book

pdf: $(EXECUTED)            ## PDF into _build/latex/, from the HTML build's executed chapters
	$(JB) --builder pdflatex .

refresh:                    ## re-execute the chapters in place after an intended change
	$(PYTHON) scripts/refresh_notebooks.py

bench:                      ## speed and memory against baselines (not part of the tests)
	$(PYTHON) benchmarks/run.py

clean:
	rm -rf _build _assets
