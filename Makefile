# Set-up, tests and the book. Run from the repository root.
PYTHON ?= python3
TEX_PACKAGES = texlive-latex-recommended texlive-latex-extra texlive-fonts-recommended \
               texlive-xetex latexmk fonts-freefont-otf xindy poppler-utils

.PHONY: setup setup-tex test test-package test-book book pdf refresh bench clean

setup:                      ## pip requirements, the package (editable) and MathJax
	$(PYTHON) -m pip install -r environment.txt
	$(PYTHON) -m pip install -e .
	npm install --no-audit --no-fund
	$(PYTHON) -c "import matplotlib.pyplot"   # build the font cache before any notebook runs

setup-tex:                  ## TeX Live for the PDF (Debian, as root)
	apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $(TEX_PACKAGES)

test: test-package test-book

test-package:
	$(PYTHON) -m pytest tests/

test-book:                  ## re-execute every chapter and compare with its stored outputs
	$(PYTHON) -m pytest --nbval book/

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

book: _assets/mathjax/tex-chtml.js   ## HTML into _build/html
	jupyter-book build --all -W -n --keep-going .

pdf:                        ## PDF into _build/latex/
	jupyter-book build --all -W -n --keep-going --builder pdflatex .

refresh:                    ## re-execute the chapters in place after an intended change
	$(PYTHON) scripts/refresh_notebooks.py

bench:                      ## speed and memory against baselines (not part of the tests)
	$(PYTHON) benchmarks/run.py

clean:
	rm -rf _build _assets
