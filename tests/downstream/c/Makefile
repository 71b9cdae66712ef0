# The C example, built the way a program outside CMake would: pkg-config compass-idl only.
PKG_CONFIG ?= pkg-config
CFLAGS ?= -O2 -Wall -Wextra
CFLAGS += $(shell $(PKG_CONFIG) --cflags compass-idl)
LDLIBS += $(shell $(PKG_CONFIG) --libs compass-idl)

attitude_echo: attitude_echo.c

clean:
	rm -f attitude_echo
.PHONY: clean
