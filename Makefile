# SPDX-License-Identifier: MIT
# tensegrity: static analysis of tensegrity structures.
# `make` builds build/libtensegrity.a and build/tensegrity; `make test` installs
# missing dependencies, builds and runs every test; `make demo` solves Example 1.

CC      ?= cc
PKGS    := gsl libcjson
# A build whose binary may be redistributed under the GPL (docs/licences.md):
# without Ipopt, whose licence is incompatible with GSL's.
ifneq ($(REDIST),)
NO_IPOPT := 1
endif
# Optional backends: built in when pkg-config finds their libraries, left out
# otherwise (NO_NLOPT=1 / NO_IPOPT=1 leave them out by hand).
ifeq ($(NO_NLOPT),)
ifeq ($(shell pkg-config --exists nlopt 2>/dev/null && echo yes),yes)
PKGS    += nlopt
CFLAGS  += -DTSG_HAVE_NLOPT
endif
endif
# Ipopt is compiled against its header and loaded at run time (dlopen) by
# src/solvers/backend_ipopt.c, so a run that does not use it does not load it.
IPOPT_SONAME ?= libipopt.so.1
ifeq ($(NO_IPOPT),)
ifeq ($(shell pkg-config --exists ipopt 2>/dev/null && echo yes),yes)
CFLAGS  += -DTSG_HAVE_IPOPT -DTSG_IPOPT_SONAME='"$(IPOPT_SONAME)"' \
           $(shell pkg-config --cflags ipopt 2>/dev/null)
LDLIBS  += -ldl
endif
endif
OPT     ?= -O3 -g
CFLAGS  += $(OPT) -std=c11 -Wall -Wextra -Wshadow -Wstrict-prototypes -Wconversion \
           -Wmissing-prototypes -D_DEFAULT_SOURCE -Iinclude \
           $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
# CHOLMOD (src/linalg/sparse_cholmod.c) is compiled against its header and loaded
# at run time (dlopen) only by large structures; GSL is linked statically
# when its archive is installed (libgsl-dev has it): both keep the start-up
# of the CLI short (README, Speed).
CHOLMOD_SONAME ?= libcholmod.so.3
CFLAGS  += -DTSG_CHOLMOD_SONAME='"$(CHOLMOD_SONAME)"'
GSL_A   := $(shell $(CC) -print-file-name=libgsl.a 2>/dev/null)
GSLCBLAS_A := $(shell $(CC) -print-file-name=libgslcblas.a 2>/dev/null)
ifeq ($(NO_STATIC_GSL)$(filter-out /%,$(GSL_A) $(GSLCBLAS_A)),)
LDLIBS  += $(GSL_A) $(GSLCBLAS_A)
LINK_PKGS := $(filter-out gsl,$(PKGS))
else
LINK_PKGS := $(PKGS)
endif
# LAPACK (the SVD and symmetric eigenproblems of the statics module,
# src/linalg/lapack.c, docs/statics.md): linked; Debian's gcc links with
# --as-needed, which records it only in binaries that call it: the CLI does
# not load it today.
LDLIBS  += $(shell pkg-config --libs lapack 2>/dev/null || echo -llapack)
LDLIBS  += $(shell pkg-config --libs $(LINK_PKGS) 2>/dev/null) -ldl -lm -pthread
BUILD   ?= build

CLI_SRC  := $(wildcard src/cli/*.c)
LIB_SRC  := $(filter-out $(CLI_SRC) src/analysis/explore_mpi.c,$(wildcard src/*/*.c))
LIB_OBJ  := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(LIB_SRC))
CLI_OBJ  := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(CLI_SRC))
TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TEST_HDR := $(wildcard tests/*.h)
HEADERS  := $(wildcard include/*.h src/*/*.h)
# The optional MPI build (below): built by `make check` when mpicc and mpirun
# are installed.
MPICC   ?= mpicc
HAVE_MPI := $(shell command -v $(MPICC) >/dev/null 2>&1 && command -v mpirun >/dev/null 2>&1 && echo yes)
MPI_BIN := $(if $(HAVE_MPI),$(BUILD)/tensegrity-mpi)
MPI_OBJ := $(patsubst src/%.c,$(BUILD)/mpi-obj/%.o,$(LIB_SRC) $(CLI_SRC) src/analysis/explore_mpi.c)

# The shared library (docs/library.md): the library's objects are compiled
# position-independent (-fno-semantic-interposition keeps the calls between
# them direct, as in the static archive) and linked against the shared GSL;
# it exports only the functions the public headers declare (the version
# script scripts/exports.sh makes from include/*.h) and hides the rest.
VERSION  := $(shell sed -n 's/^\#define TSG_VERSION "\(.*\)"/\1/p' include/tsg_version.h)
SO_MAJOR := $(shell sed -n 's/^\#define TSG_VERSION_MAJOR //p' include/tsg_version.h)
SONAME   := libtensegrity.so.$(SO_MAJOR)
SO_FILE  := libtensegrity.so.$(VERSION)
SO_LDLIBS := $(shell pkg-config --libs lapack 2>/dev/null || echo -llapack) \
             $(shell pkg-config --libs $(PKGS) 2>/dev/null) -ldl -lm -pthread
PIC     := -fPIC -fno-semantic-interposition

# `make install PREFIX=... DESTDIR=...` (docs/library.md): the CLI, the static
# and the shared library, the headers in include/tensegrity/, tensegrity.pc
# and the man page.
PREFIX  ?= /usr/local
BINDIR  ?= $(PREFIX)/bin
LIBDIR  ?= $(PREFIX)/lib
INCDIR  ?= $(PREFIX)/include
MANDIR  ?= $(PREFIX)/share/man
PCDIR   ?= $(LIBDIR)/pkgconfig

.PHONY: all deps demo test check bench bench-scale bench-path-scale bench-nodes bench-ordering bench-ref asan clean FORCE mpi install python

all: $(BUILD)/tensegrity $(TEST_BIN) $(BUILD)/numdiff $(BUILD)/check_states \
     $(BUILD)/$(SO_FILE) $(BUILD)/tensegrity.1 $(BUILD)/tensegrity.pc

deps:
	@sh scripts/install-deps.sh

demo: deps
	@$(MAKE) --no-print-directory all
	./$(BUILD)/tensegrity solve problems/example1.json

test: deps
	@$(MAKE) --no-print-directory check

# tests/install.sh checks two installs made here: into $(BUILD)/prefix, and
# staged with DESTDIR (their logs and exit statuses in $(BUILD)/install*).
check: all $(MPI_BIN) $(BUILD)/ref_prism
	@rm -rf $(BUILD)/stage $(BUILD)/prefix
	@$(MAKE) --no-print-directory install DESTDIR=$(abspath $(BUILD))/stage PREFIX=/usr \
	    >$(BUILD)/install-destdir.log 2>&1; echo $$? >$(BUILD)/install-destdir.rc
	@$(MAKE) --no-print-directory install PREFIX=$(abspath $(BUILD))/prefix \
	    >$(BUILD)/install.log 2>&1; echo $$? >$(BUILD)/install.rc
	@TSG_LDLIBS='$(LDLIBS)' sh tests/run.sh $(BUILD)

bench: all $(BUILD)/bench_path $(BUILD)/bench_backends
	@sh scripts/bench.sh $(BUILD)

# Scaling in n of the sparse Newton backend (docs/scaling.md): one process
# per n so that the peak memory is per size; the dense backend up to n = 300.
SCALE_N ?= 3 10 100 1000 10000 100000
SCALE_DENSE_N ?= 3 10 30 100 300
# Benchmark (not a test) of `tensegrity path` on large prisms
# (scripts/bench_path_scale.sh, docs/path.md "Large structures").
PATH_SCALE_N ?= 300 1000 10000
bench-path-scale: $(BUILD)/tensegrity
	@sh scripts/bench_path_scale.sh $(BUILD) $(PATH_SCALE_N)

bench-scale: $(BUILD)/bench_scale
	@echo "       n backend       reps iters  path_ms_wall path_ms_cpu iter_ms ns/strut/it setup_ms  res/tol  peak_MB"
	@for n in $(SCALE_N); do r=5; [ $$n -ge 10000 ] && r=3; ./$(BUILD)/bench_scale $$n $$r; done
	@for n in $(SCALE_DENSE_N); do r=5; [ $$n -ge 300 ] && r=3; ./$(BUILD)/bench_scale --dense $$n $$r; done

# The specialised reference solver of the thesis' prisms (scripts/ref_prism.c,
# docs/benchmarks.md): standalone, built with the library's flags but not
# linked with it; tests/ref_prism.sh checks it against the library.
# `make bench-ref` times the two side by side (not a test): BENCH_REF_ROUNDS
# interleaved rounds, prisms of BENCH_REF_N struts.
# (its sizes are ints, as in the hand-tuned code it stands for: built without
# -Wconversion's sign checks)
$(BUILD)/ref_prism: scripts/ref_prism.c scripts/bench_util.h $(BUILD)/flags | $(BUILD)
	$(CC) $(CFLAGS) -Wno-sign-conversion $(LDFLAGS) -o $@ $< -lm

BENCH_REF_ROUNDS ?= 7
BENCH_REF_N ?= 1000 10000 100000
bench-ref: $(BUILD)/ref_prism $(BUILD)/tensegrity $(BUILD)/bench_path $(BUILD)/bench_scale \
           $(BUILD)/bench_spawn
	@sh scripts/bench_ref.sh $(BUILD) $(BENCH_REF_ROUNDS) $(BENCH_REF_N)

$(BUILD)/bench_spawn: scripts/bench_spawn.c scripts/bench_util.h | $(BUILD)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $<

asan:
	@$(MAKE) --no-print-directory BUILD=build-asan OPT="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" LDFLAGS="-fsanitize=address,undefined" check

# Objects are rebuilt when the flags change (a backend built in or out).
$(BUILD)/flags: FORCE | $(BUILD)
	@echo '$(CC) $(CFLAGS)' | cmp -s - $@ || echo '$(CC) $(CFLAGS)' > $@

FORCE:

$(BUILD)/obj/%.o: src/%.c $(HEADERS) $(BUILD)/flags | $(BUILD)/obj
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(PIC) -Isrc -c $< -o $@

# The viewer's page (src/render/viewer.html) as a C string literal for src/render/viewer.c.
$(BUILD)/gen/viewer_html.h: src/render/viewer.html
	@mkdir -p $(@D)
	sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/?/\\?/g' -e 's/^/"/' -e 's/$$/\\n"/' $< >$@.tmp && mv $@.tmp $@
$(BUILD)/obj/render/viewer.o: $(BUILD)/gen/viewer_html.h
CFLAGS += -I$(BUILD)/gen

$(BUILD)/libtensegrity.a: $(LIB_OBJ)
	rm -f $@
	ar rcs $@ $^

$(BUILD)/tensegrity: $(CLI_OBJ) $(BUILD)/libtensegrity.a
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/tensegrity.map: scripts/exports.sh $(wildcard include/*.h) | $(BUILD)
	sh scripts/exports.sh $(CC) include --map >$@.tmp && mv $@.tmp $@

$(BUILD)/$(SO_FILE): $(LIB_OBJ) $(BUILD)/tensegrity.map
	$(CC) $(LDFLAGS) -shared -Wl,-soname,$(SONAME) -Wl,--version-script=$(BUILD)/tensegrity.map \
	    -Wl,--no-undefined -o $@ $(LIB_OBJ) $(SO_LDLIBS)
	ln -sf $(SO_FILE) $(BUILD)/$(SONAME)
	ln -sf $(SONAME) $(BUILD)/libtensegrity.so

# The man page, made from the CLI's own --help texts (scripts/man.sh).
$(BUILD)/tensegrity.1: $(BUILD)/tensegrity scripts/man.sh
	sh scripts/man.sh $(BUILD)/tensegrity $(VERSION) >$@.tmp && mv $@.tmp $@

# pkg-config's file; the prefix is the one given to `make install`.
$(BUILD)/tensegrity.pc: scripts/tensegrity.pc.in include/tsg_version.h $(BUILD)/flags FORCE
	@sed -e 's|@PREFIX@|$(PREFIX)|; s|@LIBDIR@|$(LIBDIR)|; s|@INCDIR@|$(INCDIR)|' \
	    -e 's|@VERSION@|$(VERSION)|; s|@REQUIRES@|$(PKGS)|' \
	    -e 's|@LIBS_PRIVATE@|$(shell pkg-config --libs lapack 2>/dev/null || echo -llapack) -ldl -lm -pthread|' \
	    scripts/tensegrity.pc.in >$@.tmp
	@cmp -s $@.tmp $@ && rm -f $@.tmp || mv $@.tmp $@

install: $(BUILD)/tensegrity $(BUILD)/libtensegrity.a $(BUILD)/$(SO_FILE) $(BUILD)/tensegrity.pc \
         $(BUILD)/tensegrity.1
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCDIR)/tensegrity \
	    $(DESTDIR)$(PCDIR) $(DESTDIR)$(MANDIR)/man1
	install -m 755 $(BUILD)/tensegrity $(DESTDIR)$(BINDIR)/tensegrity
	install -m 644 $(BUILD)/libtensegrity.a $(DESTDIR)$(LIBDIR)/libtensegrity.a
	install -m 755 $(BUILD)/$(SO_FILE) $(DESTDIR)$(LIBDIR)/$(SO_FILE)
	ln -sf $(SO_FILE) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libtensegrity.so
	install -m 644 include/*.h $(DESTDIR)$(INCDIR)/tensegrity/
	install -m 644 $(BUILD)/tensegrity.pc $(DESTDIR)$(PCDIR)/tensegrity.pc
	install -m 644 $(BUILD)/tensegrity.1 $(DESTDIR)$(MANDIR)/man1/tensegrity.1

# The Python package (python/, docs/python.md) with a copy of the shared
# library, into the active virtual environment or VENV (python/install.sh).
python: $(BUILD)/$(SO_FILE)
	@sh python/install.sh $(BUILD) $(BUILD)/$(SO_FILE)

$(BUILD)/tests/%: tests/%.c $(TEST_HDR) $(BUILD)/libtensegrity.a $(HEADERS) | $(BUILD)/tests
	$(CC) $(CFLAGS) -Isrc -Itests $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

$(BUILD)/bench_path: scripts/bench_path.c $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

$(BUILD)/bench_backends: scripts/bench_backends.c $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

# Benchmark (not a test): run time against error of every backend over a
# sweep of tolerances (scripts/bench_pareto.c, docs/benchmarks.md); writes
# $(BUILD)/pareto.csv and the plot $(BUILD)/pareto.svg.  PARETO_REPS repeats.
PARETO_REPS ?= 21
.PHONY: bench-pareto fuzz
bench-pareto: $(BUILD)/bench_pareto
	./$(BUILD)/bench_pareto $(PARETO_REPS) >$(BUILD)/pareto.csv.tmp && mv $(BUILD)/pareto.csv.tmp $(BUILD)/pareto.csv
	python3 scripts/pareto_svg.py $(BUILD)/pareto.csv $(BUILD)/pareto.svg

$(BUILD)/bench_path $(BUILD)/bench_backends $(BUILD)/bench_pareto $(BUILD)/bench_scale: scripts/bench_util.h
$(BUILD)/bench_pareto: scripts/bench_pareto.c $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

# Fuzzing the problem-file reader (tests/fuzz_read.c, docs/testing.md): the
# library built with clang and -fsanitize=fuzzer-no-link,address,undefined in
# $(BUILD)/fuzz, the harness linked with libFuzzer, FUZZ_SECONDS of fuzzing
# from a corpus seeded with problems/, tests/bad/, tests/cli/*.json and
# tests/fuzz-regress/.  Fails on a crash, a leak, a sanitizer report or a
# slow input (FUZZ_TIMEOUT seconds), leaving the input in $(BUILD)/fuzz/crashes/.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_MAX_LEN ?= 4096
FUZZ_TIMEOUT ?= 30
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
fuzz:
	@command -v $(FUZZ_CC) >/dev/null 2>&1 || { echo "make fuzz: $(FUZZ_CC) not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }
	@$(MAKE) --no-print-directory BUILD=$(BUILD)/fuzz CC=$(FUZZ_CC) NO_IPOPT=1 \
	    OPT="-O1 -g -fsanitize=fuzzer-no-link $(FUZZ_SAN)" $(BUILD)/fuzz/fuzz_read
	@rm -rf $(BUILD)/fuzz/seeds && mkdir -p $(BUILD)/fuzz/corpus $(BUILD)/fuzz/crashes \
	    $(BUILD)/fuzz/seeds/problems $(BUILD)/fuzz/seeds/bad $(BUILD)/fuzz/seeds/cli $(BUILD)/fuzz/seeds/regress
	@cp problems/*.json $(BUILD)/fuzz/seeds/problems/ && cp tests/bad/*.json $(BUILD)/fuzz/seeds/bad/ && \
	    cp tests/cli/*.json $(BUILD)/fuzz/seeds/cli/ && cp tests/fuzz-regress/*.json $(BUILD)/fuzz/seeds/regress/
	./$(BUILD)/fuzz/fuzz_read -max_total_time=$(FUZZ_SECONDS) -max_len=$(FUZZ_MAX_LEN) \
	    -timeout=$(FUZZ_TIMEOUT) -rss_limit_mb=2048 -print_final_stats=1 \
	    -artifact_prefix=$(BUILD)/fuzz/crashes/ $(BUILD)/fuzz/corpus $(BUILD)/fuzz/seeds/* || \
	    { echo "make fuzz: failed; the input is in $(BUILD)/fuzz/crashes/ (add it to tests/fuzz-regress/)" >&2; exit 1; }

$(BUILD)/tests/test_fuzz_regress: tests/fuzz_check.h
$(BUILD)/fuzz_read: tests/fuzz_read.c tests/fuzz_check.h $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) -fsanitize=fuzzer -Itests -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

$(BUILD)/bench_scale: scripts/bench_scale.c $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) -Isrc $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

# Scaling in size of tsg_solve on a structure of nodes and members
# (scripts/bench_nodes.c, docs/scaling.md): a grid of prisms of about 1,000,
# 10,000 and 100,000 members, square and as a strip, one process per size.
NODES_M ?= 1000 10000 100000
bench-nodes: $(BUILD)/bench_nodes
	@echo " members  grid    bodies  coords reps iters    wall_ms     cpu_ms us/mem/it  solve_ms verify_ms conv  peak_MB"
	@for m in $(NODES_M); do r=5; [ $$m -ge 10000 ] && r=3; [ $$m -ge 100000 ] && r=1; ./$(BUILD)/bench_nodes $$m $$r; done
	@for m in $(NODES_M); do r=5; [ $$m -ge 10000 ] && r=3; [ $$m -ge 100000 ] && r=1; ./$(BUILD)/bench_nodes --strip $$m $$r; done

$(BUILD)/bench_nodes: scripts/bench_nodes.c tests/grid_nodes.h scripts/bench_util.h $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

# The fill-reducing orderings of the sparse LDL^T on those grids
# (scripts/bench_ordering.c, docs/scaling.md "Orderings"); links CHOLMOD.
bench-ordering: $(BUILD)/bench_ordering
	@for nx in 8 24 75; do ./$(BUILD)/bench_ordering $$nx; done
	@for nx in 31 304; do ./$(BUILD)/bench_ordering --strip $$nx; done

$(BUILD)/bench_ordering: scripts/bench_ordering.c tests/grid_nodes.h scripts/bench_util.h $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) -Isrc $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a -lcholmod $(LDLIBS)

# Benchmark (not a test) of the statics module (scripts/bench_statics.c,
# docs/statics.md): equilibrium-matrix analysis of 1,000 members, force
# density form-finding of 100,800; STATICS_REPS runs each (GSL's SVD
# STATICS_GSL_REPS times).
STATICS_REPS ?= 5
STATICS_GSL_REPS ?= 3
.PHONY: bench-statics
bench-statics: $(BUILD)/bench_statics
	./$(BUILD)/bench_statics $(STATICS_REPS) $(STATICS_GSL_REPS)

$(BUILD)/bench_statics: scripts/bench_statics.c scripts/bench_util.h $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) -Isrc $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

# The stability index from the tie lines along the thesis' load paths
# (scripts/line_index.c, docs/statics.md): the CSV and the plot in $(BUILD);
# docs/line_index.svg is a copy of the plot.
.PHONY: line-index
line-index: $(BUILD)/line_index
	./$(BUILD)/line_index >$(BUILD)/line_index.csv.tmp && mv $(BUILD)/line_index.csv.tmp $(BUILD)/line_index.csv
	python3 scripts/line_index_svg.py $(BUILD)/line_index.csv $(BUILD)/line_index.svg

$(BUILD)/line_index: scripts/line_index.c $(BUILD)/libtensegrity.a $(HEADERS)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

$(BUILD)/numdiff: tests/numdiff.c | $(BUILD)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< -lm

# The independent residual of every state a command's JSON reports
# (tests/check_states.c, run by tests/cli_solve.sh, cli_path.sh, cli_explore.sh).
$(BUILD)/check_states: tests/check_states.c $(TEST_HDR) $(BUILD)/libtensegrity.a $(HEADERS) | $(BUILD)
	$(CC) $(CFLAGS) -Isrc -Itests $(LDFLAGS) -o $@ $< $(BUILD)/libtensegrity.a $(LDLIBS)

$(BUILD) $(BUILD)/obj $(BUILD)/tests:
	mkdir -p $@

# Optional: tensegrity explore across processes (docs/explore.md).  `make mpi`
# builds $(BUILD)/tensegrity-mpi from the same sources with mpicc and
# -DTSG_HAVE_MPI (src/analysis/explore_mpi.c is compiled only here), in $(BUILD)/mpi.
# Debian's Ipopt links MUMPS' sequential MPI stubs; src/solvers/backend_ipopt.c
# loads it with RTLD_DEEPBIND there so that they do not meet Open MPI's.
# `make check` builds it too when mpicc and mpirun are installed.

mpi:
	@command -v $(MPICC) >/dev/null 2>&1 || { echo "make mpi: $(MPICC) not found (apt-get install libopenmpi-dev openmpi-bin)" >&2; exit 2; }
	@$(MAKE) --no-print-directory $(BUILD)/tensegrity-mpi

$(BUILD)/tensegrity-mpi: FORCE
	@$(MAKE) --no-print-directory BUILD=$(BUILD)/mpi $(BUILD)/mpi/mpi-bin
	@cmp -s $(BUILD)/mpi/mpi-bin $@ || cp $(BUILD)/mpi/mpi-bin $@

$(BUILD)/mpi-bin: $(MPI_OBJ)
	$(MPICC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/mpi-obj/%.o: src/%.c $(HEADERS) $(BUILD)/flags | $(BUILD)/mpi-obj
	@mkdir -p $(@D)
	$(MPICC) $(CFLAGS) -DTSG_HAVE_MPI -Isrc -c $< -o $@
$(BUILD)/mpi-obj/render/viewer.o: $(BUILD)/gen/viewer_html.h

$(BUILD)/mpi-obj:
	mkdir -p $@

clean:
	rm -rf build build-asan
