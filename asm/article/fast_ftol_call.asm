; fast_ftol_call.asm -- calls the article's _fast_ftol on one float, as C code would.
;
; Computes  ftol_out = fast_ftol(ftol_in): the REAL4 rounded to a signed 32-bit integer
;           by FLD/FISTP under the FPU control word in force (default: round to nearest
;           even; NaN, inf and out-of-range values give 80000000h, integer indefinite).
; Entry     fast_ftol_call (NEAR, no arguments; returns with RET)
; Inputs    ftol_in   REAL4  the argument d                 (default 2.5)
; Outputs   ftol_out  DD     the value _fast_ftol returned in EAX
;           (_fast_ftol also leaves its own copy in its DWORD `result`)
; Registers the caller sets none. Clobbers EAX; the FPU stack is left as found.
; Calls     _fast_ftol, cdecl: the argument is pushed as its 32 bits, the callee
;           reads it at [esp+4] (_d$ = 4) and returns with `ret 0`, the caller pops it.
; Report    region fast_ftol brackets push/call/add esp; the instructions executed in
;           between are _fast_ftol's (the article measured from the call through the
;           callee's `ret`).
; Layout    fast_ftol.asm (verbatim but for its listed errata) is INCLUDEd as the LAST
;           line: it is a complete module whose END ends this one too. Its own `.586`
;           and `.MODEL FLAT` then repeat this file's: MASM ignores a repeated .MODEL
;           with a warning (A4011), and pentsim's assembler accepts it.

.586
.MODEL FLAT

PUBLIC fast_ftol_call

_DATA SEGMENT
ftol_in     REAL4   2.5
ftol_out    DD      ?
_DATA ENDS

_TEXT SEGMENT
fast_ftol_call PROC NEAR
; PMMX-BEGIN fast_ftol
        push  DWORD PTR ftol_in     ; the float argument, by value (cdecl)
        call  _fast_ftol
        add   esp, 4                ; cdecl: the caller pops its argument
; PMMX-END
        mov   ftol_out, eax
        ret
fast_ftol_call ENDP
_TEXT ENDS

INCLUDE fast_ftol.asm
