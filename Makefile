# nsbench: `make run` and `make test` work on a fresh clone (they create .venv if missing).
PY      ?= python3
VENV    ?= .venv
BIN     := $(VENV)/bin
PYTHON  := $(BIN)/python
TORCH   ?= torch==2.13.0
RAY_LAUNCHER ?= hydra-ray-launcher==1.2.2
BUDGET  ?= quick
LAUNCHER ?= local
ARGS    ?=

.PHONY: help install run test test-slow mutation power study tune tuned bench bench-gpu figures fig1 fig2 fig3 fig4 fig5 fig-aggregate fig-maze fig-conjectures fig-tuning fig-validate report pack unpack publish config-reference browse browse-web clean-venv

# .venv is (re)installed only when what pip reads changed (scripts/deps_id.py: dependencies, extras,
# entry points, packages, the torch and Ray launcher pins), not whenever pyproject.toml is touched; every target
# depends on $(BIN)/.installed, which also refuses a .venv whose nsbench is another clone's.
DEPS_ID := $(shell $(PY) scripts/deps_id.py "$(TORCH) $(RAY_LAUNCHER)" 2>/dev/null)
ifeq ($(DEPS_ID),)
$(error make: $(PY) could not read pyproject.toml (scripts/deps_id.py needs Python 3.11 or later): PY=python3.11 make ...)
endif

$(BIN)/.installed: $(BIN)/.deps-$(DEPS_ID) | venv-tree bytecode
	@touch $@

# One .venv serves one clone: an editable install elsewhere would run the other clone's code, and
# reinstalling here would re-point it (one line, exit 2). -P: this folder's own nsbench/ must not answer.
.PHONY: venv-tree
venv-tree:
	@if [ -x $(PYTHON) ]; then where=$$($(PYTHON) -P -c 'import importlib.util as u; s = u.find_spec("nsbench"); print(s.origin if s else "")' 2>/dev/null); \
	  case "$$where" in ""|$(CURDIR)/*) ;; *) echo "make: $(VENV) runs nsbench from $${where%/nsbench/__init__.py}, not this clone ($(CURDIR)): a .venv serves one clone (VENV= names this one's own; rm -rf a copied one)" >&2; exit 2;; esac; fi

# One line per step; a step's own output (pip's log) is shown only if it fails, and stops the install.
# The CPU build of torch first, so the unpinned range in pyproject does not pull CUDA.
$(BIN)/.deps-$(DEPS_ID): | venv-tree
	@step() { what=$$1; shift; echo "install: $$what"; log=$$(mktemp); \
	  if "$$@" >"$$log" 2>&1; then rm -f "$$log"; else status=$$?; cat "$$log" >&2; rm -f "$$log"; \
	    echo "install: $$what failed (exit $$status): $$*" >&2; exit $$status; fi; }; \
	test -x $(PYTHON) || step "virtual environment $(VENV)" $(PY) -m venv $(VENV); \
	step "pip (upgrade)" $(PYTHON) -m pip install -q --upgrade pip; \
	step "$(TORCH) (CPU build)" $(PYTHON) -m pip install -q "$(TORCH)"; \
	step 'nsbench, editable, with extras test, local, slurm, ray, gpu, tracking, tune' $(PYTHON) -m pip install -q -e ".[test,local,slurm,ray,gpu,tracking,tune]"; \
	step "$(RAY_LAUNCHER) (without its cloudpickle<3 pin: joblib needs 3)" $(PYTHON) -m pip install -q --no-deps "$(RAY_LAUNCHER)"
	@rm -f $(BIN)/.deps-* && touch $@

help:                           ## every target and what it does (installs nothing)
	@awk '/^[a-zA-Z0-9 _-]+:.*## / { target = $$0; sub(/:.*/, "", target); text = $$0; sub(/.*## /, "", text); \
	  printf "  make %-18s %s\n", target, text }' $(firstword $(MAKEFILE_LIST))

install: $(BIN)/.installed      ## .venv with nsbench and every extra, nothing run (every target installs it first)

run: $(BIN)/.installed          ## the default job: a small real run that learns
	$(PYTHON) -m nsbench $(ARGS)

test: $(BIN)/.installed         ## the fast test suite
	$(PYTHON) -m pytest $(ARGS)

test-slow: $(BIN)/.installed    ## full-length parity episodes and the memory soak
	$(PYTHON) -m pytest -m slow $(ARGS)

clean-venv:                     ## remove .venv (the next target reinstalls it)
	rm -rf $(VENV)

# The tree's own modules byte-compiled before any target runs (a no-op where they are up to date):
# pip compiles what it installs but not an editable install's source, and where PYTHONDONTWRITEBYTECODE
# is set (this image sets it) every nsbench process compiled its ~65 modules again (0.1 s each time;
# the test suite starts hundreds). compileall writes the .pyc files whatever that variable says.
.PHONY: bytecode
bytecode: | $(BIN)/.deps-$(DEPS_ID)  ## byte-compile nsbench/ and analysis/ (each target that runs them does it first)
	@$(PYTHON) -m compileall -q nsbench analysis >/dev/null 2>&1 || true  # a speed-up only: a file that does not compile is the import's to report

# The manual as a site (MkDocs + Material, mkdocs.yml) in results/site: the config reference is
# regenerated from the schema first, and any warning (a broken link, a page not in the nav) fails it.
.PHONY: docs
SITE ?= $(RESULTS)/site
docs: $(BIN)/.installed         ## the manual as a site in results/site (open results/site/index.html)
	@$(PYTHON) -c "import mkdocs, material" 2>/dev/null || { echo "install: mkdocs, mkdocs-material"; \
	  $(PYTHON) -m pip install -q "mkdocs==1.6.1" "mkdocs-material==9.8.2"; }
	$(PYTHON) scripts/site_index.py   # the home page is the README (tests/test_docs.py checks it)
	NO_MKDOCS_2_WARNING=1 $(PYTHON) -m mkdocs build --strict --clean -d $(SITE)
config-reference: $(BIN)/.installed  ## regenerate docs/manual/config.md from the schema (tests/test_docs.py checks it)
	$(PYTHON) -m nsbench.config.reference > docs/manual/config.md.tmp && mv docs/manual/config.md.tmp docs/manual/config.md

RUN ?= results
browse: $(BIN)/.installed       ## open saved recordings: make browse RUN=results/sweeps/sparsity/quick (no display: the web viewer)
	@scripts/browse.sh native $(RUN) $(BIN)/rerun

browse-web: $(BIN)/.installed   ## the same in a web viewer on 127.0.0.1 (WEB_PORT 9090, GRPC_PORT 9876) with its ssh tunnel
	@scripts/browse.sh web $(RUN) $(BIN)/rerun

# --- figures: each target runs only the sweep points without a complete result, then draws ---
RERUN ?= off
RESULTS ?= results
# VARIANT: paper (the text) | authors (the reference code), e.g. make fig5 VARIANT=authors
VARIANT ?= paper
# FINAL: the definition of final performance, paper | authors (their box plots' value)
FINAL ?= paper
# BACKEND: empty (the config's auto) | mujoco | gym | mjx, e.g. make fig5 BUDGET=paper LAUNCHER=fleet BACKEND=mjx
BACKEND ?=
# variant=paper is the default and is not passed, so the folders of paper runs keep their names
SWEEP = $(PYTHON) -m nsbench budget=$(BUDGET) launcher=$(LAUNCHER) rerun=$(RERUN) quiet=true \
	$(if $(filter-out paper,$(VARIANT)),variant=$(VARIANT)) $(if $(BACKEND),backend=$(BACKEND))
# FROM: a results bundle to draw from instead of running sweeps, e.g.
#   make report FROM=docs/results/quick.parquet   (trains nothing; the published runs)
FROM ?=
DRAW = $(PYTHON) -m nsbench.analysis --budget $(BUDGET) --root $(RESULTS) --variant $(VARIANT) --final $(FINAL) \
	$(if $(FROM),--from $(FROM))
# a figure's sweeps, or nothing but the install when it is drawn from a bundle
needs = $(if $(FROM),$(BIN)/.installed,$(1))
sweep-%: $(BIN)/.installed
	$(SWEEP) +sweep=$* hydra.sweep.dir=$(RESULTS)/sweeps/$*/$(BUDGET)

# --- equal tuning budgets (hydra/sweeper=nsbench_optuna): TRIALS Optuna trials per method on the tuning
# seed 1000, then each method's best on the evaluation seeds 0-4 (nsbench/launch/tuning.py)
TRIALS ?= 20
TASK ?= hopper
TUNED = es ns_knn ns_ae nsr_knn nsr_ae
tune: $(BIN)/.installed          ## every method tuned with the same TRIALS on TASK (resumes)
	@for m in $(TUNED); do $(SWEEP) +tune=$$m env=$(TASK) hydra.sweeper.trials=$(TRIALS) $(ARGS) \
		hydra.sweep.dir=$(RESULTS)/sweeps/tune/$(BUDGET)/$(TASK)/$$m || exit $$?; done
tuned: $(BIN)/.installed         ## each tuned method's best configuration on the evaluation seeds 0-4
	$(PYTHON) -m nsbench.launch.tuning tuned --root $(RESULTS) --budget $(BUDGET) --env $(TASK) -- \
		launcher=$(LAUNCHER) rerun=$(RERUN) quiet=true $(ARGS)

fig1 fig2: $(call needs,sweep-methods)  ## Figs 1-2: the methods sweep's learning curves, pure novelty and with reward (BUDGET, LAUNCHER)
	$(DRAW) $@
fig-aggregate: $(call needs,sweep-methods)   ## IQM, mean, P(X > Y) and performance profiles across tasks
	$(DRAW) fig_aggregate
fig3 fig4: $(call needs,sweep-sparsity)  ## Figs 3-4: the sparsity sweep's box plots, NS-AE and NSR-AE
	$(DRAW) $@
fig5: $(call needs,sweep-seq_length sweep-archive_size)  ## Fig 5: sequence length and archive size on Hopper
	$(DRAW) $@
fig-maze: $(call needs,sweep-maze)              ## the deceptive maze: 5 methods x 5 seeds, minutes on 2 cores
	$(DRAW) fig_maze
fig-tuning: $(call needs,tune tuned)  ## tuning curves and the tuned methods on the evaluation seeds (TASK, TRIALS)
	$(DRAW) fig_tuning
fig-conjectures: $(call needs,sweep-conjectures)  ## the paper's two conjectures on Hopper: 40 runs (66 min on 2 cores shared with another sweep)
	$(DRAW) fig_conjectures
# claim 6 of the report: the bench's novelty timings (make bench writes them too)
$(RESULTS)/bench/novelty.json: | $(BIN)/.installed
	$(PYTHON) -m nsbench.bench --parts novelty --out $(RESULTS)/bench
# the report's sweeps are the budget's (budget.sweeps; budget=long: methods only), run one after another
report: $(call needs,$(BIN)/.installed $(RESULTS)/bench/novelty.json)  ## the claims report of the budget's sweeps (runs them first)
	$(if $(FROM),,sweeps=$$($(PYTHON) -m nsbench.launch.sweep_summary $(BUDGET)) && $(MAKE) --no-print-directory $$sweeps)
	$(DRAW) report

# --- declared studies (conf/protocol/<study>.yaml): the power before the runs, then the runs it declares ---
STUDY ?= paper
LOOK ?=
PILOTS ?= docs/results/quick.parquet docs/results/long.parquet
power: $(BIN)/.installed         ## per claim row the seeds for 80% power, the two-look threshold, the cost
	$(PYTHON) -m nsbench.analysis power --protocol conf/protocol/$(STUDY).yaml $(foreach p,$(PILOTS),--pilot $(p))
study: $(BIN)/.installed         ## the runs conf/protocol/STUDY.yaml declares, up to LOOK (ARGS=--plan: the cost)
	$(PYTHON) -m nsbench.analysis study --protocol conf/protocol/$(STUDY).yaml $(if $(LOOK),--look $(LOOK)) -- \
		launcher=$(LAUNCHER) rerun=$(RERUN) quiet=true $(ARGS)

# --- published results: one Parquet bundle (README, "Published results") ---
# one bundle per budget: docs/results/quick.parquet, docs/results/long.parquet
BUNDLE ?= docs/results/$(BUDGET).parquet
PACK_INCLUDE ?= sweeps/*/$(BUDGET)/*
pack: $(BIN)/.installed         ## add every complete run of $(RESULTS)/sweeps/*/$(BUDGET) to $(BUNDLE)
	$(PYTHON) -m nsbench.analysis pack $(RESULTS) -o $(BUNDLE) $(foreach p,$(PACK_INCLUDE),--include '$(p)')
unpack: $(BIN)/.installed       ## the bundle's runs as run folders under $(RESULTS): sweeps then skip them
	$(PYTHON) -m nsbench.analysis unpack $(BUNDLE) -o $(RESULTS)
publish: $(BIN)/.installed      ## docs/'s figures and report regenerated from $(BUNDLE) (what CI checks)
	$(PYTHON) -m nsbench.analysis publish --from $(BUNDLE) --docs docs --budget $(BUDGET)
# the figures of the budget's sweeps (budget=long: fig1, fig2, fig-aggregate), then its report
figures: $(BIN)/.installed      ## every figure the budget's sweeps draw, then the report
	figs=$$($(PYTHON) -m nsbench.launch.sweep_summary $(BUDGET) --figures) && $(MAKE) --no-print-directory $$figs report

# Does nsbench reproduce the reference code? Both variants against the authors' logged runs
# (README). The smoke budget keeps its own 3 generations; VALIDATE_SEEDS=0 for a quick look.
# 301 and 251 generations: iteration 300 (250) for both centre orders (nsbench.core.final.updates_done).
VALIDATE_SEEDS ?= 0,1,2,3,4
VALIDATE = $(PYTHON) -m nsbench budget=$(BUDGET) launcher=$(LAUNCHER) rerun=$(RERUN) quiet=true seed=$(VALIDATE_SEEDS)
generations_for = $(if $(filter smoke,$(BUDGET)),,generations=$(1))
fig-validate: $(BIN)/.installed  ## nsbench against the authors' logged runs, both variants (VALIDATE_SEEDS)
	$(if $(FROM),,$(VALIDATE) +sweep=validate_pendulum $(call generations_for,301) hydra.sweep.dir=$(RESULTS)/sweeps/validate_pendulum/$(BUDGET))
	$(if $(FROM),,$(VALIDATE) +sweep=validate_locomotion $(call generations_for,251) hydra.sweep.dir=$(RESULTS)/sweeps/validate_locomotion/$(BUDGET))
	$(if $(FROM),,$(VALIDATE) +sweep=validate_double_pendulum $(call generations_for,251) hydra.sweep.dir=$(RESULTS)/sweeps/validate_double_pendulum/$(BUDGET))
	$(PYTHON) -m nsbench.analysis validate --budget $(BUDGET) --root $(RESULTS) $(if $(FROM),--from $(FROM))

$(BIN)/.bench-installed: $(BIN)/.installed
	$(PYTHON) -m pip install -q -e ".[bench]"
	touch $@

bench: $(BIN)/.bench-installed  ## speed and memory: ratios measured side by side (docs/manual/performance.md)
	$(PYTHON) -m nsbench.bench --out $(RESULTS)/bench $(ARGS)
$(BIN)/.mutation-installed: $(BIN)/.installed
	$(PYTHON) -m pip install -q -e ".[mutation]"
	touch $@

# mutmut on the core modules ([tool.mutmut] in pyproject.toml), with the tests that cover them; it
# resumes: a second run keeps the kills, traces every test again, and checks the mutants without a
# result, those whose code changed, and every survivor again (tests/mutation/fresh.py says why).
MUTATION_JOBS ?= 1
mutation: $(BIN)/.mutation-installed  ## mutation score of the core modules and every survivor (docs/manual/reliability.md)
	$(PYTHON) -m tests.mutation.fresh
	$(BIN)/mutmut run --max-children $(MUTATION_JOBS) > $(RESULTS)/mutation.log 2>&1 || (tail -20 $(RESULTS)/mutation.log; exit 1)
	$(PYTHON) -m tests.mutation.score

# bench-gpu: backend=mjx at the fleets the sweeps form (1, 20, 60 runs) and the paper-budget projection.
# Offline on a GPU machine without a .venv: from the carried wheels/ (scripts/gpu_check.sh download)
# into the machine's own Python (GPU_PYTHON) beside its JAX and torch; else in .venv as everything else.
GPU_PYTHON ?= python3
WHEELS ?= wheels
bench-gpu:                       ## backend=mjx at fleets of 1, 20, 60 runs and the paper-budget projection
	@if [ ! -x $(PYTHON) ] && [ -d $(WHEELS) ]; then \
	  PYTHON=$(GPU_PYTHON) WHEELS=$(WHEELS) scripts/gpu_check.sh bench $(RESULTS)/bench $(ARGS); \
	else $(MAKE) --no-print-directory $(BIN)/.installed && $(PYTHON) -m nsbench.bench --parts mjx --out $(RESULTS)/bench $(ARGS); fi
