// Embeds the default model file in the binary (compiled only when the file exists; see
// src/model/CMakeLists.txt, which passes its absolute path). The assembler's .incbin copies
// the file's bytes into read-only data between two symbols, so the program needs no path
// to find its model. ELF (Linux) assembler syntax.
#ifndef VOICEFACE_DEFAULT_MODEL_PATH
#error "VOICEFACE_DEFAULT_MODEL_PATH must name the model file to embed"
#endif

__asm__(".section .rodata.voiceface_default_model,\"a\",@progbits\n"
        ".balign 16\n"
        ".global voiceface_default_model_begin\n"
        ".hidden voiceface_default_model_begin\n"
        "voiceface_default_model_begin:\n"
        ".incbin \"" VOICEFACE_DEFAULT_MODEL_PATH "\"\n"
        ".global voiceface_default_model_end\n"
        ".hidden voiceface_default_model_end\n"
        "voiceface_default_model_end:\n"
        ".byte 0\n"
        ".previous\n");
