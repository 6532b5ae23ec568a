# The course's two commands: `make book` and `make test` (see README.md).
VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
BUILD   := _build/html
# The student build: the student repository written by `python -m robodyn.release`
# (solutions replaced by placeholders, fingerprints in place of the answer key), built on
# its own.
STUDENT_SRC := _build/student-src
STUDENT     := _build/student
JB      := $(VENV)/bin/jupyter-book build
# Without STUDENT_REPO the student edition gets no launch buttons and no repository link:
# they would open the instructor's repository.
NO_LAUNCH := -e '/binderhub_url:/d' -e '/colab_url:/d' \
             -e 's/use_repository_button: true/use_repository_button: false/'
JBFLAGS := -W -n --keep-going

.PHONY: book book-student test test-browser lab notebooks setup clean

$(STAMP): requirements.txt pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $(STAMP)

setup: $(STAMP)

book: $(STAMP)
	$(JB) . $(JBFLAGS)
	@echo
	@echo "The course is built: open $(CURDIR)/$(BUILD)/index.html"

book-student: $(STAMP)
	rm -rf $(STUDENT_SRC) $(STUDENT)
	$(PY) -m robodyn.release . --out $(STUDENT_SRC) --quiet
	sed -i -e 's/^title: "\(.*\)"/title: "\1 (student edition)"/' \
	    $(if $(STUDENT_REPO),-e 's|^  url: .*|  url: $(STUDENT_REPO)|',$(NO_LAUNCH)) \
	    $(STUDENT_SRC)/_config.yml
	$(if $(STUDENT_REPO),,@echo "No STUDENT_REPO given: the student edition is built without \
	launch buttons (Binder, Colab) and repository link, which would open the instructor's \
	repository. make book-student STUDENT_REPO=URL adds them, pointing at URL.")
	$(JB) $(STUDENT_SRC) --path-output $(STUDENT) $(JBFLAGS)
	@echo
	@echo "The student edition is built: open $(CURDIR)/$(STUDENT)/_build/html/index.html"

test: $(STAMP)
	$(PY) -m pytest tests -p no:cacheprovider --ignore=tests/test_browser.py
	$(PY) -m pytest --nbval lectures --nbval-sanitize-with lectures/sanitize.cfg \
	    --nbval-cell-timeout=120 -p no:cacheprovider
	$(VENV)/bin/ruff check src tests tools lectures benchmarks
	rm -rf _build
	$(JB) . $(JBFLAGS)
	$(MAKE) --no-print-directory book-student
	$(MAKE) --no-print-directory test-browser

# Every page of both builds in headless Chromium (installed with apt-get when it is
# missing and we are root; skipped with a message otherwise).
test-browser: $(STAMP)
	ROBODYN_INSTALL_CHROMIUM=1 $(PY) -m pytest tests/test_browser.py -p no:cacheprovider -rs

lab: $(STAMP)
	$(PY) -m pip install --quiet jupyterlab
	$(VENV)/bin/jupyter lab lectures

# For maintainers: re-run every lecture and store its outputs (then commit them).
notebooks: $(STAMP)
	$(PY) tools/run_notebooks.py lectures/*.ipynb

clean:
	rm -rf _build
