; W41: TCP/IP checksum, Listing 21.1 [GPBB ch.21], 16-bit operations in 32-bit code.
; Stated: the annotated schedule (documented rules without prefix shadowing) gives 6
; cycles per iteration, but the loop measured 5 cycles per iteration (the prefix of the
; 2-cycle ADD AX,[ESI] is hidden); with ADC AX,0 changed to ADC EAX,0, 4 cycles per
; iteration (measured). P5, 32-bit protected mode, cached buffer. ECX = words.
.586
.MODEL FLAT
.DATA
ALIGN 32
buffer  DW      256 DUP(1234h)
words   DD      4
.CODE
w41 PROC
        MOV     ESI, OFFSET buffer
        MOV     ECX, [words]
        CLD
; PMMX-BEGIN l21_1
        sub     ax,ax           ;initialize the checksum

ckloop:
        add     ax,[esi]        ;cycle 1 U-pipe prefix byte
                                ;cycle 1 V-pipe idle (no pairing w/prefix)
                                ;cycle 2 U-pipe 1st half of ADD
                                ;cycle 2 V-pipe idle (register contention)
                                ;cycle 3 U-pipe 2nd half of ADD
                                ;cycle 3 V-pipe idle (register contention)
        adc     ax,0            ;cycle 4 U-pipe prefix byte
                                ;cycle 4 V-pipe idle (no pairing w/prefix)
                                ;cycle 5 U-pipe ADC AX,0
        add     esi,2           ;cycle 5 V-pipe
        dec     ecx             ;cycle 6 U-pipe
        jnz     ckloop          ;cycle 6 V-pipe
; PMMX-END
        CLD
        MOV     ESI, OFFSET buffer
        MOV     ECX, [words]
        CLD
; PMMX-BEGIN l21_1_eax
        sub     ax,ax
ckloop2:
        add     ax,[esi]
        adc     eax,0
        add     esi,2
        dec     ecx
        jnz     ckloop2
; PMMX-END
        CLD
        RET
w41 ENDP
END w41
