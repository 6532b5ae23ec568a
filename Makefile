# The course's two commands: `make book` and `make test` (see README.md).
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
BUILD  := _build/html

.PHONY: book test lab notebooks setup clean

$(STAMP): requirements.txt pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $(STAMP)

setup: $(STAMP)

book: $(STAMP)
	$(VENV)/bin/jupyter-book build . -W -n --keep-going
	@echo
	@echo "The course is built: open $(CURDIR)/$(BUILD)/index.html"

test: $(STAMP)
	$(PY) -m pytest tests -p no:cacheprovider
	$(PY) -m pytest --nbval lectures --nbval-sanitize-with lectures/sanitize.cfg \
	    --nbval-cell-timeout=120 -p no:cacheprovider
	$(VENV)/bin/ruff check src tests tools lectures benchmarks
	rm -rf _build
	$(VENV)/bin/jupyter-book build . -W -n --keep-going

lab: $(STAMP)
	$(PY) -m pip install --quiet jupyterlab
	$(VENV)/bin/jupyter lab lectures

# For maintainers: re-run every lecture and store its outputs (then commit them).
notebooks: $(STAMP)
	$(PY) tools/run_notebooks.py lectures/*.ipynb

clean:
	rm -rf _build
