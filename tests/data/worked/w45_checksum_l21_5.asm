; W45: TCP/IP checksum, Listing 21.5, inner loop [GPBB ch.21]. Stated: 4 cycles per
; iteration (2 dwords). P5, buffer cached and aligned. ECX = iterations.
.586
.MODEL FLAT
.DATA
ALIGN 32
buffer  DD      512 DUP(12345678h)
trips   DD      4
.CODE
w45 PROC
        MOV     ESI, OFFSET buffer
        MOV     ECX, [trips]
        SUB     EAX, EAX
        SUB     EBX, EBX
        SUB     EDX, EDX
        CLD
; PMMX-BEGIN l21_5
ckloop:
        add     eax,edx          ;cycle 1 U-pipe
        mov     edx,[esi]        ;cycle 1 V-pipe
        adc     eax,ebx          ;cycle 2 U-pipe
        mov     ebx,[esi+4]      ;cycle 2 V-pipe
        adc     eax,0            ;cycle 3 U-pipe
        add     esi,8            ;cycle 3 V-pipe
        dec     ecx              ;cycle 4 U-pipe
        jnz     ckloop           ;cycle 4 V-pipe
; PMMX-END
        CLD
        RET
w45 ENDP
END w45
