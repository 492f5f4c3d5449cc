; W7: cache set thrashing loop [A00 §7]. The three loads of `thrash` map to one set: on the
; 2-way P54C every load misses ("60 or so" clocks per iteration, depending on L2); on the
; 4-way P55C they stay cached. `fixed` moves the third address across a 32-byte boundary:
; 3 clocks per iteration on both (except the first). ESI divisible by 32; EDX = trips.
.586
.MODEL FLAT
.DATA
ALIGN 32
buf     DB      (20*4096 + 64) DUP(0)
trips   DD      4
.CODE
w07 PROC
        MOV     ESI, OFFSET buf
        MOV     EDX, [trips]
        CLD
; PMMX-BEGIN thrash
AGAIN:  MOV  EAX, [ESI]
        MOV  EBX, [ESI + 13*4096 +  4]
        MOV  ECX, [ESI + 20*4096 + 28]
        DEC  EDX
        JNZ  AGAIN
; PMMX-END
        CLD
        MOV     EDX, [trips]
        CLD
; PMMX-BEGIN fixed
AGAIN2: MOV  EAX, [ESI]
        MOV  EBX, [ESI + 13*4096 +  4]
        MOV  ECX, [ESI + 20*4096 + 32]
        DEC  EDX
        JNZ  AGAIN2
; PMMX-END
        CLD
        RET
w07 ENDP
END w07
