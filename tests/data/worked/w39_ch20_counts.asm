; W39: other counts of GPBB ch.20 (AND [EBX],AL / AND [ECX],DL = 5 is in w05_rmw_pair.asm).
; Stated: `ADD [MemVar],EAX` alone 3 cycles; split into `mov edx,[MemVar] / add edx,eax /
; mov [MemVar],edx` and interleaved with unrelated work, 1.5 cycles effective (3 cycles for
; the 3 + 3 instructions); `mov bx,[esi]` in 32-bit code 1.5-2 cycles (the size prefix);
; `SHR EDX,CL` 4 cycles, no pairing; `SHR EDX,10` 1 cycle, U-pairable. P5.
.586
.MODEL FLAT
.DATA
ALIGN 32
MemVar  DD      3
other   DD      8 DUP(1)
.CODE
w39 PROC
        MOV     ESI, OFFSET other
        MOV     ECX, 5
        CLD
; PMMX-BEGIN add_mem
        ADD     [MemVar],EAX
; PMMX-END
        CLD
; PMMX-BEGIN split
        mov     edx,[MemVar]
        add     ebx,1
        add     edx,eax
        add     edi,1
        mov     [MemVar],edx
        add     ebp,1
; PMMX-END
        CLD
        NEG     EDI
        NEG     EDI
        NEG     EDI
; PMMX-BEGIN mov_bx
        mov     bx,[esi]
; PMMX-END
        CLD
; PMMX-BEGIN shr_cl
        SHR     EDX,CL
; PMMX-END
        CLD
; PMMX-BEGIN shr_imm
        SHR     EDX,10
        NOP
; PMMX-END
        CLD
        RET
w39 ENDP
END w39
