# Standalone hexa_sym C bundle: `make` builds libhexa.so, libhexa.a and the example program.
# Written by `hexa codegen --out DIR`; needs only a C99 compiler and libm.
CC ?= cc
CFLAGS ?= -O3 -std=c99 -fPIC -Wall
LDLIBS = -lm
SRC = hexa_gen.c hexa_kernels.c hexa_refine.c hexa_gram.c hexa_batch.c
OBJ = $(SRC:.c=.o)

all: libhexa.so libhexa.a example

%.o: %.c hexa_gen.h hexa_sizes.h hexa_kernels.h hexa_jacobi.h hexa_gram.h batch_common.h hexa_batch.h
	$(CC) $(CFLAGS) -c $< -o $@

libhexa.so: $(OBJ)
	$(CC) -shared -o $@ $(OBJ) $(LDLIBS)

libhexa.a: $(OBJ)
	ar rcs $@ $(OBJ)

example: example.c libhexa.a
	$(CC) $(CFLAGS) -o $@ example.c libhexa.a $(LDLIBS)

clean:
	rm -f $(OBJ) libhexa.so libhexa.a example

.PHONY: all clean
