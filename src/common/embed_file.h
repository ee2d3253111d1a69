#pragma once
// Files built into the program (the default model, the review page): the assembler's
// .incbin copies a file's bytes into read-only data between the symbols NAME_begin and
// NAME_end, followed by a NUL, so the program needs no path to find them. Use it once,
// at namespace scope, in a .cpp compiled with the file's absolute path (the CMake of the
// target passes it and rebuilds the object when the file changes); declare the symbols
// where they are read as
//   extern "C" const char NAME_begin[]; extern "C" const char NAME_end[];
// ELF (Linux) assembler syntax.
#define VOICEFACE_EMBED_FILE(NAME, PATH)                      \
  __asm__(".section .rodata." #NAME ",\"a\",@progbits\n"       \
          ".balign 16\n"                                       \
          ".global " #NAME "_begin\n"                          \
          ".hidden " #NAME "_begin\n" #NAME "_begin:\n"        \
          ".incbin \"" PATH "\"\n"                             \
          ".global " #NAME "_end\n"                            \
          ".hidden " #NAME "_end\n" #NAME "_end:\n"            \
          ".byte 0\n"                                          \
          ".previous\n")
