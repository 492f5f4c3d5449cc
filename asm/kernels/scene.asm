; scene.asm -- the software thread of the article's mixed-rendering demo: the spans of a
; small procedurally textured object, drawn through the shared Z-buffer.
;
; The article ends with "a full-screen scene is rendered by two threads. The hardware
; thread uses a traditional rendering pipeline for the majority of the scene; the
; software thread renders a high-quality, small object using procedural textures." This
; is the software thread, per triangle of the object, written here from that sentence and
; the article's sections (none of this driver is printed in the article):
;
;   1. sceneSetup: the polygon set-up's float -> integer conversions ("in the polygon
;      setup part ... there are many places where ftol is called"): every span record of
;      the triangle holds ten REAL4 values computed by the caller's float set-up; each is
;      converted by the article's _fast_ftol (FLD / FISTP, round to nearest) into the
;      record's integer fields. All the x87 work of a triangle comes first, so the
;      x87 <-> MMX switch happens once per triangle, not once per span.
;   2. one scene pass per span (marbleScenePassMMX, woodScenePassMMX): the perspective
;      pass of passes.asm (perspSetup, SIMD_Octave_UV, pixel 0 = pixel 1, the _UV texture
;      routine), then the lighting of section 7 (SIMD_Light, effect #1 or #2), then
;      scanlineOut, the article's Z-buffer integration template (sections #1-#4), which
;      merges the span into the screen through the Z-buffer the hardware thread filled.
;
; A span record (SPAN_BYTES bytes, written by the caller; pentsim/scene/software.py reads
; these equates from the assembled listing):
;   SPAN_N      DD  Num_Pix, 0 .. 256 (uv_out); 0 draws nothing
;   SPAN_SCREEN DD  -> the screen word of the span's first pixel
;   SPAN_ZBUF   DD  -> its Z-buffer word (signed 16-bit, smaller is nearer)
;   SPAN_FLOATS 10 REAL4, the caller's float set-up, in fixed-point units:
;               u, v, du, dv, ddu, ddv   texels * 2^22 (10.22), Table 1's u + p du +
;                                        p(p-1)/2 ddu for pixel p
;               z, dz                    depth * 2^16 (16.16) of pixel 0, step per pixel
;               spec, dspec              the interpolated specular term * 2^14 (Q14) of
;                                        pixel 0, step per pixel
;   SPAN_INTS   10 DD, fast_ftol of each float, same order (written by sceneSetup): the
;               first six are perspSetup's parameter block.
;
; Entry points (NEAR, cdecl):
;   sceneSetup(records, count)       fast_ftol every float of `count` records
;   marbleScenePassMMX(record, num_octaves, effect)
;   woodScenePassMMX(record, num_octaves, effect, linear)
;                                    one span; effect 0 (no lighting), 1 or 2; linear <> 0
;                                    picks SIMD_Wood_Linear_UV, 0 SIMD_Wood_Sqrt_UV
;   SIMD_Light(spec, alignPixNum, effect)
;                                    lights the alignPixNum RGB565 colours in turbulenceBuf
;                                    in place; spec -> DD spec, dspec (Q14)
;   _fast_ftol(d)                    the article's, copied (see below)
;
; Lighting (section 7): output = (Ka + Kds * effected) * Texture_Color with effected =
; Specular * frac, frac = colour / 512 - floor(colour / 512) (effect #1) or turb / 64 -
; floor(turb / 64) (effect #2). In 16-bit fixed point, four pixels per iteration:
;   spec    Q14 words, pixel p = spec + p dspec (PADDW of 4 dspec per group, wrapping)
;   frac    colour AND 511 (Q9) or turbulence AND 63 (Q6), shifted left by 1 or 4
;   effected  PMULHW(frac << k, spec) = floor(spec * frac * 2^8): Q8
;   factor  Ka + PMULHW(effected << 4, Kds << 4) = Ka + floor(Kds * effected / 2^8), Q8
;   channel code = min((code * factor + 128) >> 8, 31 or 63) (PMULLW, PADDW, PSRLW; the
;           clamp is (x OR (x > max)) AND max with PCMPGTW)
; lightKa, lightKds hold Ka and Kds << 4 (Q8) in every word; the harness writes them from
; pentsim/reference/scene.py, the twin (which repeats every step above).
; Effect #2 needs the turbulence, which the texture routine overwrites with colours, so
; the pass copies it to lightTurb first (memcpy16).
;
; fast_ftol: a MASM program has one END, and both passes.asm (through
; perspective_setup.asm) and asm/article/fast_ftol.asm end with one, so the article's
; four instructions are repeated below, unchanged; tests/scene/test_scene_asm.py checks
; that they encode to the same bytes as asm/article/fast_ftol.asm.
;
; Registers  every entry preserves EBX, ESI, EDI, EBP; the passes end with EMMS;
;            sceneSetup leaves the x87 stack empty.
; Report  regions light_loop (one group of four pixels) and scene_ftol (one conversion).
; The program: this file, then (last line) passes.asm, INCLUDEd unchanged.

.586
.MMX
.MODEL FLAT

PUBLIC sceneSetup, marbleScenePassMMX, woodScenePassMMX, SIMD_Light, _fast_ftol

SPAN_N      = 0
SPAN_SCREEN = 4
SPAN_ZBUF   = 8
SPAN_FLOATS = 12
SPAN_FIELDS = 10
SPAN_INTS   = SPAN_FLOATS + 4 * SPAN_FIELDS
SPAN_BYTES  = SPAN_INTS + 4 * SPAN_FIELDS + 4   ; 96: keeps every record 8-aligned
INT_Z       = SPAN_INTS + 24
INT_DZ      = SPAN_INTS + 28
INT_SPEC    = SPAN_INTS + 32

.DATA
; qwords first, and a multiple of 8 bytes, like every module of passes.asm
lightKa     DQ  ?                   ; Ka (Q8) per word: written by the harness
lightKds    DQ  ?                   ; Kds << 4 (Q8) per word: written by the harness
lightRound  DQ  0080008000800080h   ; 128 per word: round the last product
light31     DQ  001F001F001F001Fh   ; the red and blue maximum
light63     DQ  003F003F003F003Fh   ; the green maximum
lightFx1    DQ  01FF01FF01FF01FFh   ; effect #1: colour AND 511 (Q9) ...
            DQ  1                   ;            ... shifted left by 1
lightFx2    DQ  003F003F003F003Fh   ; effect #2: turbulence AND 63 (Q6) ...
            DQ  4                   ;            ... shifted left by 4
result      DD  0                   ; _fast_ftol's (the article's "result dd 0")
scenePad    DD  0

LIGHT_BSS SEGMENT DWORD USE32 PUBLIC 'BSS' ; alone in its segment: an overrun faults
lightTurb   DW  1024 DUP(0)         ; effect #2: the turbulence before the texture routine
LIGHT_BSS ENDS

.CODE
; ---- sceneSetup(records, count) ---------------------------------------------------------
sceneSetup PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   esi, [esp+16]             ; ESI -> the first record
        mov   ebx, [esp+20]             ; EBX = records left
        test  ebx, ebx
        jz    ss_done
ss_record:
        xor   edi, edi                  ; EDI = byte offset of the field
ss_field:
; PMMX-BEGIN scene_ftol
        push  DWORD PTR [esi+edi+SPAN_FLOATS]
        call  _fast_ftol
        add   esp, 4
        mov   [esi+edi+SPAN_INTS], eax
; PMMX-END
        add   edi, 4
        cmp   edi, 4 * SPAN_FIELDS
        jb    ss_field
        add   esi, SPAN_BYTES
        dec   ebx
        jnz   ss_record
ss_done:
        pop   edi
        pop   esi
        pop   ebx
        ret
sceneSetup ENDP

; ---- the scene passes --------------------------------------------------------------------
_sp_span$   = 8
_sp_oct$    = 12
_sp_effect$ = 16
_sp_linear$ = 20

marbleScenePassMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _sp_effect$[ebp]
        push  DWORD PTR _sp_oct$[ebp]
        push  DWORD PTR _sp_span$[ebp]
        call  sceneBegin                ; EAX = alignPixNum
        add   esp, 12
        mov   ebx, eax
        test  eax, eax
        jz    msp_out
        push  eax
        push  OFFSET uv_out
        call  SIMD_Marble_UV
        add   esp, 8
msp_out:
        push  DWORD PTR _sp_effect$[ebp]
        push  ebx
        push  DWORD PTR _sp_span$[ebp]
        call  sceneEnd
        add   esp, 12
        emms
        pop   ebx
        pop   ebp
        ret
marbleScenePassMMX ENDP

woodScenePassMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _sp_effect$[ebp]
        push  DWORD PTR _sp_oct$[ebp]
        push  DWORD PTR _sp_span$[ebp]
        call  sceneBegin
        add   esp, 12
        mov   ebx, eax
        test  eax, eax
        jz    wsp_out
        push  eax
        push  OFFSET uv_out
        cmp   DWORD PTR _sp_linear$[ebp], 0
        je    wsp_sqrt
        call  SIMD_Wood_Linear_UV
        jmp   wsp_done
wsp_sqrt:
        call  SIMD_Wood_Sqrt_UV
wsp_done:
        add   esp, 8
wsp_out:
        push  DWORD PTR _sp_effect$[ebp]
        push  ebx
        push  DWORD PTR _sp_span$[ebp]
        call  sceneEnd
        add   esp, 12
        emms
        pop   ebx
        pop   ebp
        ret
woodScenePassMMX ENDP

; sceneBegin(record, num_octaves, effect) -- a perspective pass up to its texture routine:
; the Z-buffer template's z_buffer, z_start, dz from the record; passBegin (alignPixNum,
; memset); when alignPixNum > 0: perspSetup, SIMD_Octave_UV, pixel 0 = pixel 1 and, for
; effect #2, the turbulence copied to lightTurb. Returns EAX = alignPixNum. Clobbers ECX,
; EDX, MM0-MM7.
sceneBegin PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  esi
        mov   esi, _sp_span$[ebp]       ; ESI -> the record
        mov   eax, [esi+SPAN_ZBUF]
        mov   z_buffer, eax
        mov   eax, [esi+INT_Z]
        mov   z_start, eax
        mov   eax, [esi+INT_DZ]
        mov   dz, eax
        push  DWORD PTR [esi+SPAN_N]
        call  passBegin
        add   esp, 4
        mov   ebx, eax                  ; EBX = alignPixNum
        test  eax, eax
        jz    sb_done                   ; perspective_setup needs n_iter >= 1
        push  eax
        lea   eax, [esi+SPAN_INTS]
        push  eax
        call  perspSetup                ; uv_out
        add   esp, 8
        push  DWORD PTR _sp_oct$[ebp]
        push  OFFSET turbulenceBuf
        mov   eax, ebx
        shr   eax, 2
        push  eax
        push  OFFSET uv_out
        call  SIMD_Octave_UV
        add   esp, 16
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax    ; pixel 0 = pixel 1
        cmp   DWORD PTR _sp_effect$[ebp], 2
        jne   sb_done
        push  ebx
        push  OFFSET turbulenceBuf
        push  OFFSET lightTurb
        call  memcpy16
        add   esp, 12
sb_done:
        mov   eax, ebx
        pop   esi
        pop   ebx
        pop   ebp
        ret
sceneBegin ENDP

; sceneEnd(record, alignPixNum, effect) -- SIMD_Light (effect <> 0, alignPixNum > 0), then
; scanlineOut(screen, Num_Pix) through the Z-buffer. Clobbers EAX, ECX, EDX, MM0-MM7.
sceneEnd PROC NEAR
        push  ebp
        mov   ebp, esp
        push  esi
        mov   esi, [ebp+8]              ; ESI -> the record
        mov   eax, [ebp+12]             ; EAX = alignPixNum
        test  eax, eax
        jz    se_out
        cmp   DWORD PTR [ebp+16], 0
        je    se_out
        push  DWORD PTR [ebp+16]
        push  eax
        lea   eax, [esi+INT_SPEC]
        push  eax
        call  SIMD_Light
        add   esp, 12
se_out:
        push  DWORD PTR [esi+SPAN_N]
        push  DWORD PTR [esi+SPAN_SCREEN]
        call  scanlineOut
        add   esp, 8
        pop   esi
        pop   ebp
        ret
sceneEnd ENDP

; ---- SIMD_Light(spec, alignPixNum, effect) ---------------------------------------------
; ESI -> the colours (turbulenceBuf), EBX -> frac's source (the colours for effect #1,
; lightTurb for #2), EDX -> lightFx1 or lightFx2, ECX = groups of four;
; MM6 = | spec+3d | spec+2d | spec+d | spec | (Q14 words), MM7 = | 4d | 4d | 4d | 4d |.
SIMD_Light PROC NEAR
        push  ebx
        push  esi
        mov   eax, [esp+12]             ; EAX -> spec, dspec
        mov   ecx, [esp+16]
        shr   ecx, 2                    ; ECX = groups
        jz    sl_done
        mov   esi, OFFSET turbulenceBuf
        mov   ebx, esi
        mov   edx, OFFSET lightFx1
        cmp   DWORD PTR [esp+20], 2
        jne   sl_fx1
        mov   ebx, OFFSET lightTurb
        mov   edx, OFFSET lightFx2
sl_fx1:
        push  edi
        push  ebp
        mov   edi, [eax]                ; EDI = spec
        mov   ebp, [eax+4]              ; EBP = dspec
        lea   eax, [edi+ebp]            ; spec + d
        shl   eax, 16
        mov   ax, di                    ; EAX = | spec+d | spec |
        movd  mm6, eax
        lea   edi, [edi+ebp*2]          ; spec + 2d
        lea   eax, [edi+ebp]            ; spec + 3d
        shl   eax, 16
        mov   ax, di                    ; EAX = | spec+3d | spec+2d |
        movd  mm7, eax
        punpckldq mm6, mm7              ; MM6 = the four pixels' spec
        shl   ebp, 2
        movd  mm7, ebp
        punpcklwd mm7, mm7
        punpckldq mm7, mm7              ; MM7 = 4d per word
        pop   ebp
        pop   edi
sl_quad:
; PMMX-BEGIN light_loop
        movq  mm0, [esi]                ; MM0 = four colours
        movq  mm1, [ebx]                ; MM1 = frac's source
        pand  mm1, [edx]                ; frac: colour AND 511 or turbulence AND 63
        psllw mm1, [edx+8]              ;       << 1 or << 4
        pmulhw mm1, mm6                 ; effected = Specular * frac (Q8)
        psllw mm1, 4
        pmulhw mm1, lightKds            ; Kds * effected (Q8)
        paddw mm1, lightKa              ; factor = Ka + Kds * effected (Q8)
        movq  mm2, mm0
        psrlw mm2, 11                   ; MM2 = red codes
        movq  mm3, mm0
        psllw mm3, 5
        psrlw mm3, 10                   ; MM3 = green codes
        movq  mm4, mm0
        psllw mm4, 11
        psrlw mm4, 11                   ; MM4 = blue codes
        pmullw mm2, mm1
        pmullw mm3, mm1
        pmullw mm4, mm1
        paddw mm2, lightRound
        paddw mm3, lightRound
        paddw mm4, lightRound
        psrlw mm2, 8
        psrlw mm3, 8
        psrlw mm4, 8
        movq  mm5, mm2
        pcmpgtw mm5, light31
        por   mm2, mm5
        pand  mm2, light31              ; red = min(red, 31)
        movq  mm5, mm3
        pcmpgtw mm5, light63
        por   mm3, mm5
        pand  mm3, light63              ; green = min(green, 63)
        movq  mm5, mm4
        pcmpgtw mm5, light31
        por   mm4, mm5
        pand  mm4, light31              ; blue = min(blue, 31)
        psllw mm2, 11
        psllw mm3, 5
        por   mm2, mm3
        por   mm2, mm4
        movq  [esi], mm2                ; the lit colours
        paddw mm6, mm7                  ; spec += 4d
        add   esi, 8
        add   ebx, 8
        dec   ecx
        jnz   sl_quad
; PMMX-END
sl_done:
        pop   esi
        pop   ebx
        ret
SIMD_Light ENDP

; ---- the article's fast_ftol, unchanged (asm/article/fast_ftol.asm) ----------------------
    _d$ = 4

    _fast_ftol PROC NEAR
        fld   DWORD PTR _d$[esp]
        fistp DWORD PTR result
        mov   eax , DWORD PTR result
        ret 0
    _fast_ftol ENDP

INCLUDE passes.asm
