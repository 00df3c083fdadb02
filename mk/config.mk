# mk/config.mk - configuration stamps and quiet output, shared by the
# Makefile and mk/firmware.mk.
#
# A stamp is a small file that holds one part of the build's configuration
# as text (the compiler and its flags, whether libpng was found and with
# which flags, ...). It is written while make reads the makefiles, and only
# when its text differs from what the file already holds, so its time is
# the time that part of the configuration last changed. Whatever that part
# affects lists the stamp as a prerequisite and is rebuilt exactly when it
# changes: a package installed or removed between two runs, a changed
# CFLAGS, PNG=0 on the command line.
#
#   $(call fxd_stamp,FILE,VAR[,STALE])
#     writes $(VAR)'s value to FILE when it differs from FILE's text; when it
#     does, also removes the files STALE (what a part that is now off built
#     before, which nothing would otherwise remove).
#
# The value must not be empty (a missing file reads as empty): start it with
# the part's name.
#
# A dry run (make -n) writes and removes nothing: a stamp that would change
# is made out of date instead, so make -n shows what the change rebuilds.

# Equal strings: each is a substring of the other.
fxd_same = $(and $(findstring x$1x,x$2x),$(findstring x$2x,x$1x))
fxd_dry := $(findstring n,$(firstword -$(MAKEFLAGS)))
fxd_stamp = $(if $(call fxd_same,$(file <$1),$(strip $($2))),,$(if $(fxd_dry),$(eval $1: fxd-force ; @: configuration changed),$(shell mkdir -p $(dir $1))$(file >$1,$(strip $($2)))$(if $3,$(shell rm -f $3))))
.PHONY: fxd-force
fxd-force: ;

# Quiet output: one line a step ("  CC      build/.../remap_c.o"); V=1 prints
# every command in full instead. Errors and warnings show either way.
# A recipe says  @$(call msg,CC,$@)  and runs its command as  $(Q)cmd.
V ?= 0
ifeq ($(V),1)
Q :=
msg = :
else
Q := @
msg = printf '  %-7s %s\n' '$1' '$2'
endif
