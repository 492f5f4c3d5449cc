; W37: the same loop with one instruction added [GPBB ch.21]. Stated: 3 cycles per
; iteration (JNZ lands in U and runs alone). P5, branch predicted. The harness reads the
; stored-to line first, so the stores hit L1 (no write-allocate: a line only read is cached).
.586
.MODEL FLAT
.DATA
ALIGN 32
buf     DD      64 DUP(0)
trips   DD      4
.CODE
w37 PROC
        MOV     ESI, OFFSET buf
        MOV     ECX, [trips]
        MOV     EAX, DWORD PTR [buf]       ; the destination is cached too
        CLD
; PMMX-BEGIN w37
LoopTop:
   inc edx           ;U-pipe cycle 1
   mov [esi],eax     ;V-pipe cycle 1
   add esi,4         ;U-pipe cycle 2
   dec ecx           ;V-pipe cycle 2
   jnz LoopTop       ;U-pipe cycle 3
                     ;V-pipe idle cycle 3
                     ; because JNZ can't
                     ; pair in the U-pipe
; PMMX-END
        CLD
        RET
w37 ENDP
END w37
