; first/ -- the texture kernels as first written, kept beside the tuned ones in asm/kernels/
; so that `pentsim diff`, `pentsim render --kernels first` and the methods chart can show
; what the tuning bought. They were written from the article's prose, one routine at a
; time, without scheduling them for the U/V pipes. Every file here is the state of
; asm/kernels/ before the tuning (git log asm/kernels/first/ ; the only edit: the
; article's Z-buffer sections are INCLUDEd from ../../article/). Same entry points,
; same arguments, same tables (in their first layout: word tables), same pixels.
;
; passes.asm -- the article's scanline passes (Listings 1 and 2: woodPassMMX,
; marblePassMMX), their perspective-corrected forms, the grey turbulence pass behind the
; `noise`/`fbm` renders, and the scanline output: memcpy, or the article's Z-buffer
; integration template when a Z-buffer is set. The whole program: it INCLUDEs every
; texture module and, last, perspective_setup.asm (whose END ends it).
;
; A pass, as Listing 1 (woodPassMMX) does it:
;     alignPixNum = (Num_Pix + 3) & 0xFFFFFFFC;              (an unsigned __int16)
;     memset(turbulenceBuf, 0, sizeof(__int16) * alignPixNum);
;     SIMD_Octave(u_init, v_init, du, dv, alignPixNum >> 2, turbulenceBuf, num_octaves);
;     turbulenceBuf[0] = turbulenceBuf[1];
;     SIMD_Wood_Linear(u_init, v_init, du, dv, alignPixNum);  or SIMD_Wood_Sqrt(...)
;     memcpy(screen_buffer, turbulenceBuf, sizeof(__int16) * Num_Pix);
; Listing 2's marblePassMMX calls SIMD_Marble(u_init, du, alignPixNum) instead. The
; listings' `num_octaves = 3` and `if (LINEAR == TRUE)` are arguments here. The memset and
; memcpy are memset16/memcpy16 below; the final copy is scanlineOut (see Z-buffer).
;
; Entry points (NEAR, cdecl; all coordinates 10.22 texels, 00400000h = 1.0, signed):
;   woodPassMMX(u_init, v_init, du, dv, Num_Pix, screen_buffer, num_octaves, linear)
;   marblePassMMX(u_init, v_init, du, dv, Num_Pix, screen_buffer, num_octaves)
;   turbulencePassMMX(u_init, v_init, du, dv, Num_Pix, screen_buffer, num_octaves)
;       pixel p at (u_init + p du, v_init + p dv); 0 <= Num_Pix <= 1024 (turbulenceBuf);
;       linear <> 0 picks SIMD_Wood_Linear, 0 SIMD_Wood_Sqrt; turbulencePassMMX colours
;       with SIMD_Gray.
;   woodPassPerspMMX(u_init, v_init, du, dv, ddu, ddv, Num_Pix, screen_buffer,
;                    num_octaves, linear)
;   marblePassPerspMMX(u_init, v_init, du, dv, ddu, ddv, Num_Pix, screen_buffer,
;                      num_octaves)
;   turbulencePassPerspMMX(u_init, v_init, du, dv, ddu, ddv, Num_Pix, screen_buffer,
;                          num_octaves)
;       the article's quadratic perspective approximation: pixel p at
;       U_p = u + p du + p(p-1)/2 ddu (Table 1), likewise V. perspective_setup.asm (the
;       ddu/ddv set-up and its PADDD loop, called as it is) writes U, V of pixels 4k+1 and
;       4k+3 to uv_out; SIMD_Octave_UV and the _UV texture routines read them, and average
;       the even pixels ("only two U, V, DU, DV, DDU, and DDV terms need to be tracked:
;       pixels number one and three"). 0 <= Num_Pix <= 4 * MAX_ITER = 256 (uv_out).
;   memset16(dst, words), memcpy16(dst, src, words), scanlineOut(screen_buffer, Num_Pix)
;       the passes' helpers (memset16: words a multiple of 4).
; Z-buffer  scanlineOut copies with memcpy16 while z_buffer = 0. With z_buffer <> 0 it
;       merges turbulenceBuf into the screen through the article's Z-buffer integration
;       template instead: Section #1 from z_start, dz (16.16), Section #2 for each group
;       of four pixels, Sections #3/#4 for the one to three end pixels (INCLUDEd from
;       asm/article/, unchanged). The caller sets z_buffer (-> the scanline's Z words),
;       z_start and dz before each pass; the template advances z_buffer.
; Tables  written by the harness before the first call (pentsim/kernels/tables.py):
;       perm, gradTable (simd_octave.asm), sqrtTable, woodTable (simd_wood.asm),
;       MarbleTable (simd_marble.asm), grayTable (simd_gray.asm).
; Registers  every entry preserves EBX, ESI, EDI, EBP; passes end with EMMS; the helpers
;       leave the MMX state to their caller.

.586
.MMX
.MODEL FLAT

PUBLIC woodPassMMX, marblePassMMX, turbulencePassMMX
PUBLIC woodPassPerspMMX, marblePassPerspMMX, turbulencePassPerspMMX
PUBLIC memset16, memcpy16, scanlineOut, turbulenceBuf

TURB_WORDS = 1024

.DATA
high_z        DQ  ?                 ; the Z-buffer template's variables (section #1)
low_z         DQ  ?
z_inc         DQ  ?
z_buffer      DD  0                 ; -> Z words of the scanline; 0 = no Z-buffer
z_start       DD  0                 ; 16.16 Z of pixel 0
dz            DD  0                 ; 16.16 Z step per pixel
passPad       DD  0                 ; (keeps the module's data a multiple of 8 bytes)
_BSS SEGMENT DWORD USE32 PUBLIC 'BSS' ; alone in its segment: an overrun faults
turbulenceBuf DW  TURB_WORDS DUP(0) ; Listing 1's "static unsigned __int16 turbulenceBuf[1024]"
_BSS ENDS

INCLUDE simd_octave.asm
INCLUDE simd_wood.asm
INCLUDE simd_marble.asm
INCLUDE simd_gray.asm

.CODE
; Arguments of the passes, EBP frame ([EBP+8] = the first).
_pass_u$      = 8
_pass_v$      = 12
_pass_du$     = 16
_pass_dv$     = 20
_pass_n$      = 24                  ; Num_Pix
_pass_screen$ = 28
_pass_oct$    = 32
_pass_linear$ = 36
_ppass_ddu$    = 24                 ; the perspective passes: ddu, ddv after dv
_ppass_n$      = 32
_ppass_screen$ = 36
_ppass_oct$    = 40
_ppass_linear$ = 44

woodPassMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _pass_n$[ebp]
        call  passBegin                 ; alignPixNum, memset
        add   esp, 4
        mov   ebx, eax                  ; EBX = alignPixNum
        push  DWORD PTR _pass_oct$[ebp]
        push  OFFSET turbulenceBuf
        shr   eax, 2
        push  eax
        push  DWORD PTR _pass_dv$[ebp]
        push  DWORD PTR _pass_du$[ebp]
        push  DWORD PTR _pass_v$[ebp]
        push  DWORD PTR _pass_u$[ebp]
        call  SIMD_Octave
        add   esp, 28
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax    ; pixel 0 = pixel 1
        push  ebx
        push  DWORD PTR _pass_dv$[ebp]
        push  DWORD PTR _pass_du$[ebp]
        push  DWORD PTR _pass_v$[ebp]
        push  DWORD PTR _pass_u$[ebp]
        cmp   DWORD PTR _pass_linear$[ebp], 0
        je    wp_sqrt
        call  SIMD_Wood_Linear
        jmp   wp_out
wp_sqrt:
        call  SIMD_Wood_Sqrt
wp_out:
        add   esp, 20
        push  DWORD PTR _pass_n$[ebp]
        push  DWORD PTR _pass_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
woodPassMMX ENDP

marblePassMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _pass_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        push  DWORD PTR _pass_oct$[ebp]
        push  OFFSET turbulenceBuf
        shr   eax, 2
        push  eax
        push  DWORD PTR _pass_dv$[ebp]
        push  DWORD PTR _pass_du$[ebp]
        push  DWORD PTR _pass_v$[ebp]
        push  DWORD PTR _pass_u$[ebp]
        call  SIMD_Octave
        add   esp, 28
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax
        push  ebx
        push  DWORD PTR _pass_du$[ebp]
        push  DWORD PTR _pass_u$[ebp]
        call  SIMD_Marble
        add   esp, 12
        push  DWORD PTR _pass_n$[ebp]
        push  DWORD PTR _pass_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
marblePassMMX ENDP

turbulencePassMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _pass_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        push  DWORD PTR _pass_oct$[ebp]
        push  OFFSET turbulenceBuf
        shr   eax, 2
        push  eax
        push  DWORD PTR _pass_dv$[ebp]
        push  DWORD PTR _pass_du$[ebp]
        push  DWORD PTR _pass_v$[ebp]
        push  DWORD PTR _pass_u$[ebp]
        call  SIMD_Octave
        add   esp, 28
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax
        push  ebx
        call  SIMD_Gray
        add   esp, 4
        push  DWORD PTR _pass_n$[ebp]
        push  DWORD PTR _pass_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
turbulencePassMMX ENDP

woodPassPerspMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _ppass_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        test  eax, eax
        jz    wpp_out                   ; perspective_setup needs n_iter >= 1
        push  eax
        lea   eax, _pass_u$[ebp]
        push  eax
        call  perspSetup                ; uv_out
        add   esp, 8
        push  DWORD PTR _ppass_oct$[ebp]
        push  OFFSET turbulenceBuf
        mov   eax, ebx
        shr   eax, 2
        push  eax
        push  OFFSET uv_out
        call  SIMD_Octave_UV
        add   esp, 16
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax
        push  ebx
        push  OFFSET uv_out
        cmp   DWORD PTR _ppass_linear$[ebp], 0
        je    wpp_sqrt
        call  SIMD_Wood_Linear_UV
        jmp   wpp_done
wpp_sqrt:
        call  SIMD_Wood_Sqrt_UV
wpp_done:
        add   esp, 8
wpp_out:
        push  DWORD PTR _ppass_n$[ebp]
        push  DWORD PTR _ppass_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
woodPassPerspMMX ENDP

marblePassPerspMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _ppass_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        test  eax, eax
        jz    mpp_out
        push  eax
        lea   eax, _pass_u$[ebp]
        push  eax
        call  perspSetup
        add   esp, 8
        push  DWORD PTR _ppass_oct$[ebp]
        push  OFFSET turbulenceBuf
        mov   eax, ebx
        shr   eax, 2
        push  eax
        push  OFFSET uv_out
        call  SIMD_Octave_UV
        add   esp, 16
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax
        push  ebx
        push  OFFSET uv_out
        call  SIMD_Marble_UV
        add   esp, 8
mpp_out:
        push  DWORD PTR _ppass_n$[ebp]
        push  DWORD PTR _ppass_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
marblePassPerspMMX ENDP

turbulencePassPerspMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _ppass_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        test  eax, eax
        jz    tpp_out
        push  eax
        lea   eax, _pass_u$[ebp]
        push  eax
        call  perspSetup
        add   esp, 8
        push  DWORD PTR _ppass_oct$[ebp]
        push  OFFSET turbulenceBuf
        mov   eax, ebx
        shr   eax, 2
        push  eax
        push  OFFSET uv_out
        call  SIMD_Octave_UV
        add   esp, 16
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax
        push  ebx
        call  SIMD_Gray
        add   esp, 4
tpp_out:
        push  DWORD PTR _ppass_n$[ebp]
        push  DWORD PTR _ppass_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
turbulencePassPerspMMX ENDP

; passBegin(Num_Pix) -- Listing 1's first two statements: returns EAX = alignPixNum =
; (Num_Pix + 3) & 0xFFFFFFFC kept to 16 bits (its type is unsigned __int16), and clears
; that many turbulence words. Clobbers ECX, EDX.
passBegin PROC NEAR
        mov   eax, [esp+4]
        add   eax, 3
        and   eax, 0FFFCh
        push  eax
        push  OFFSET turbulenceBuf
        call  memset16                  ; leaves EAX alone
        add   esp, 8
        ret
passBegin ENDP

; perspSetup(params, alignPixNum) -- runs perspective_setup.asm for a scanline: copies
; the six dwords at params (u, v, du, dv, ddu, ddv: a perspective pass's first six
; arguments) into its variables, sets n_iter = alignPixNum >> 2 (1 .. MAX_ITER) and calls
; it; uv_out then holds U, V of pixels 4k+1, 4k+3. Clobbers EAX, ECX, EDX, MM0-MM7.
perspSetup PROC NEAR
        mov   edx, [esp+4]
        mov   eax, [edx]
        mov   u, eax
        mov   eax, [edx+4]
        mov   v, eax
        mov   eax, [edx+8]
        mov   du, eax
        mov   eax, [edx+12]
        mov   dv, eax
        mov   eax, [edx+16]
        mov   ddu, eax
        mov   eax, [edx+20]
        mov   ddv, eax
        mov   eax, [esp+8]
        shr   eax, 2
        mov   n_iter, eax
        call  perspective_setup
        ret
perspSetup ENDP

; memset16(dst, words) -- memset(dst, 0, 2 * words) for words a multiple of 4, one MOVQ
; per four words. Clobbers ECX, EDX, MM0.
memset16 PROC NEAR
        mov   edx, [esp+4]
        mov   ecx, [esp+8]
        shr   ecx, 2
        jz    ms_done
        pxor  mm0, mm0
ms_quad:
        movq  [edx], mm0
        add   edx, 8
        dec   ecx
        jnz   ms_quad
ms_done:
        ret
memset16 ENDP

; memcpy16(dst, src, words) -- memcpy(dst, src, 2 * words): MOVQ per four words, then
; the one to three words left. Clobbers EAX, ECX, EDX, MM0.
memcpy16 PROC NEAR
        push  esi
        push  edi
        mov   edi, [esp+12]
        mov   esi, [esp+16]
        mov   ecx, [esp+20]
        mov   edx, ecx
        shr   ecx, 2
        jz    mc_tail
mc_quad:
        movq  mm0, [esi]
        movq  [edi], mm0
        add   esi, 8
        add   edi, 8
        dec   ecx
        jnz   mc_quad
mc_tail:
        and   edx, 3
        jz    mc_done
mc_word:
        mov   ax, [esi]
        mov   [edi], ax
        add   esi, 2
        add   edi, 2
        dec   edx
        jnz   mc_word
mc_done:
        pop   edi
        pop   esi
        ret
memcpy16 ENDP

; scanlineOut(screen_buffer, Num_Pix) -- the last statement of a pass: the Num_Pix words
; of turbulenceBuf to the screen, by memcpy16, or through the article's Z-buffer template
; when z_buffer <> 0 (see the header). Reads up to three words of turbulenceBuf past
; Num_Pix (within alignPixNum). Clobbers EAX, ECX, EDX, MM0-MM4.
scanlineOut PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   edi, [esp+16]             ; EDI = screen pointer (the template's)
        cmp   z_buffer, 0
        jne   so_zbuf
        push  DWORD PTR [esp+20]
        push  OFFSET turbulenceBuf
        push  edi
        call  memcpy16
        add   esp, 12
        jmp   so_done
so_zbuf:
; PMMX-BEGIN zbuf_section1
INCLUDE ../../article/zbuf_section1.inc
; PMMX-END
        mov   ebx, OFFSET turbulenceBuf ; EBX = the colours of the current group
        mov   ecx, [esp+20]
        shr   ecx, 2                    ; ECX = groups of four (the template leaves ECX)
        jz    so_tail
so_group:
        movq  mm1, [ebx]                ; MM1 = the group's four colours
; PMMX-BEGIN zbuf_section2
INCLUDE ../../article/zbuf_section2.inc
; PMMX-END
        add   edi, 8
        add   ebx, 8
        dec   ecx
        jnz   so_group
so_tail:
        mov   edx, [esp+20]
        and   edx, 3                    ; EDX = end pixels (section #4's counter)
        jz    so_done                   ; none: section #4's DEC/JNZ must not start at 0
        movq  mm3, [ebx]                ; MM3 = the end pixels' colours
; PMMX-BEGIN zbuf_section3
INCLUDE ../../article/zbuf_section3.inc
; PMMX-END
; PMMX-BEGIN zbuf_section4
INCLUDE ../../article/zbuf_section4.inc
; PMMX-END
so_done:
        pop   edi
        pop   esi
        pop   ebx
        ret
scanlineOut ENDP

; perspective_setup.asm comes last: it declares u, v, du, dv, ddu, ddv, n_iter, uv_out
; and the PROC perspective_setup, and its END ends this program.
INCLUDE perspective_setup.asm
