# Standalone hexa_sym C bundle: `make` builds libhexa.so, libhexa.a and the example program.
# Written by `hexa codegen --out DIR`; needs only a C99 compiler and libm.
CC ?= cc
CFLAGS ?= -O3 -std=c99 -fPIC -Wall
LDLIBS = -lm
SRC = hexa_gen.c hexa_kernels.c hexa_refine.c cond_gram.c hexa_batch.c hexa_simd.c hexa_simd_avx2.c hexa_simd_avx512.c
OBJ = $(SRC:.c=.o)
HDR = hexa_gen.h hexa_sizes.h hexa_kernels.h hexa_jacobi.h cond_gram.h batch_common.h hexa_batch.h \
      hexa_simd.h hexa_simd_block.h hexa_links.h hexa_core_lanes.h cond_gram_lanes.h simd_lanes.h simd_finish.h

# SIMD across poses (hexa_simd.h): on x86-64 the per-level units get their instruction sets, without
# FMA contraction so that every level gives the scalar path's results; elsewhere they build as stubs.
ifeq ($(shell uname -m),x86_64)
hexa_simd_avx2.o: SIMD_FLAGS = -mavx2 -mfma -ffp-contract=off -Wno-psabi
hexa_simd_avx512.o: SIMD_FLAGS = -mavx512f -ffp-contract=off -Wno-psabi
endif

all: libhexa.so libhexa.a example

%.o: %.c $(HDR)
	$(CC) $(CFLAGS) $(SIMD_FLAGS) -c $< -o $@

libhexa.so: $(OBJ)
	$(CC) -shared -o $@ $(OBJ) $(LDLIBS)

libhexa.a: $(OBJ)
	ar rcs $@ $(OBJ)

example: example.c libhexa.a
	$(CC) $(CFLAGS) -o $@ example.c libhexa.a $(LDLIBS)

clean:
	rm -f $(OBJ) libhexa.so libhexa.a example

.PHONY: all clean
